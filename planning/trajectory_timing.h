#pragma once

// Time-optimal timing of a joint path under per-joint velocity and acceleration limits, after
// Kunz & Stilman (2012): the waypoints are joined by straight segments blended with circular arcs
// that stay within `blend_tolerance` of each waypoint, the path is parametrised by arc length s,
// and the timing is found in the (s, s_dot) phase plane: the maximum-velocity curve from the
// velocity limits and the arcs' curvature, a backward pass at maximum deceleration from the end
// (and from every point where the curve caps the speed), and a forward pass at maximum
// acceleration from the start. The phase plane is resolved on a grid of `grid_step` in s (each
// step solves the acceleration bounds of all joints exactly); the result is sampled every `dt`.

#include <Eigen/Core>
#include <vector>

#include "common/robot.h"

namespace pomona {

struct TimingOptions {
  double blend_tolerance = 0.05;  // rad: largest distance of the path from an inner waypoint
  double grid_step = 0.002;       // rad of arc length between phase-plane grid points
  double dt = 1.0 / 240.0;        // s between output samples (the controller rate)
};

// Times `waypoints` (each of the same size as vmax and amax; consecutive duplicates are dropped).
// The trajectory starts and ends at rest exactly at the first and last waypoint. Throws
// std::invalid_argument for mismatched sizes or non-positive limits.
JointTrajectory TimeOptimalTrajectory(const std::vector<Eigen::VectorXd>& waypoints,
                                      const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax,
                                      const TimingOptions& options = {});

}  // namespace pomona
