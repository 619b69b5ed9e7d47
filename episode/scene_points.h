#pragma once

// Obstacle points of an orchard section for planning benchmarks and tests: points on the
// surfaces of branches, spurs, posts and wires every `spacing` m, in the arm base frame. (The
// harvest loop builds its map from camera depth instead.)

#include <Eigen/Geometry>
#include <vector>

#include "sim/orchard.h"

namespace pomona {

std::vector<Eigen::Vector3d> ObstaclePointsInBase(const Orchard& orchard,
                                                  const Eigen::Isometry3d& X_WB, double spacing);

}  // namespace pomona
