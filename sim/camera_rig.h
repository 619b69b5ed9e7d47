#pragma once

// Where the scenario's cameras are. The base camera is fixed to the robot base; until the arm
// model exists, a wrist view is placed where the global-to-local strategy would put it: on the
// line from the arm's shoulder to a target, a set distance in front of the target.

#include <Eigen/Geometry>

#include "common/camera.h"
#include "common/scenario.h"

namespace pomona {

CameraIntrinsics IntrinsicsOf(const CameraConfig& camera);
// Robot base frame B in W: origin on the ground under the arm, x along the row, y towards it.
Eigen::Isometry3d RobotBasePose(const Scenario& scenario);
// Base camera optical frame in W, from cameras.base.mount_xyz_m and tilt_deg.
Eigen::Isometry3d BaseCameraPose(const Scenario& scenario);
// A wrist view `distance` metres from `target`, looking at it from the arm's side.
Eigen::Isometry3d WristViewPose(const Scenario& scenario, const Eigen::Vector3d& target,
                                double distance);

}  // namespace pomona
