#include "perception/perception.h"

#include <stdexcept>

namespace pomona {

Perception MakePerception(const PerceptionConfig& c, std::uint64_t seed) {
  Perception p;
  if (c.kind == "oracle") {
    p.detector = std::make_unique<OracleDetector>(c.min_pixels);
    p.estimator = std::make_unique<OracleGraspEstimator>(c.oracle_centre_noise_m, c.oracle_angle_noise_deg, seed);
  } else if (c.kind == "classical") {
    p.detector = std::make_unique<ClassicalDetector>(c.min_pixels);
    p.estimator = std::make_unique<ClassicalGraspEstimator>();
  } else {
    throw std::invalid_argument("perception.kind: '" + c.kind +
                                "' is not available in this build (use oracle or classical)");
  }
  return p;
}

}  // namespace pomona
