#pragma once

// The detector and grasp estimator named by `perception.kind`.

#include <cstdint>
#include <memory>

#include "common/scenario.h"
#include "perception/detector.h"
#include "perception/grasp_estimator.h"

namespace pomona {

struct Perception {
  std::unique_ptr<Detector> detector;
  std::unique_ptr<GraspEstimator> estimator;
};

// Throws std::invalid_argument for a3n weights that are missing or unusable
// (the message names the file).
Perception MakePerception(const PerceptionConfig& config, std::uint64_t seed);

}  // namespace pomona
