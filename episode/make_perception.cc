#include "episode/make_perception.h"

#include <stdexcept>

#include "perception/a3n/a3n_perception.h"

namespace pomona {

Perception MakePerception(const PerceptionConfig& c, std::uint64_t seed) {
  Perception p;
  switch (c.kind) {
    case PerceptionKind::kOracle:
      p.detector = std::make_unique<OracleDetector>(c.min_pixels);
      p.estimator = std::make_unique<OracleGraspEstimator>(c.oracle_centre_noise_m, c.oracle_angle_noise_deg, seed);
      break;
    case PerceptionKind::kClassical:
      p.detector = std::make_unique<ClassicalDetector>(c.min_pixels);
      p.estimator = std::make_unique<ClassicalGraspEstimator>();
      break;
    case PerceptionKind::kA3n: {
      try {
        const std::string rpn = c.a3n_rpn_model.empty() ? a3n::DefaultRpnModel() : c.a3n_rpn_model;
        const std::string grasp = c.a3n_grasp_model.empty() ? a3n::DefaultGraspModel() : c.a3n_grasp_model;
        p.detector = std::make_unique<a3n::A3nDetector>(rpn, c.a3n_score_threshold, c.min_pixels, c.a3n_refine_px);
        p.estimator = std::make_unique<a3n::A3nGraspEstimator>(grasp);
      } catch (const std::runtime_error& e) {
        throw std::invalid_argument(std::string("perception.kind a3n: ") + e.what());
      }
      break;
    }
  }
  return p;
}

}  // namespace pomona
