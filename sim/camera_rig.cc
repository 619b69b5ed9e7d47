#include "sim/camera_rig.h"

#include <cmath>

#include "sim/orchard.h"

namespace pomona {

CameraIntrinsics IntrinsicsOf(const CameraConfig& c) {
  return CameraIntrinsics::FromHorizontalFov(c.width, c.height, c.hfov_deg * M_PI / 180.0);
}

Eigen::Isometry3d RobotBasePose(const Scenario& s) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Eigen::Vector3d(s.robot.x_m, -ArmDistanceFromTrunks(s), 0.0);
  return X_WB;
}

Eigen::Isometry3d BaseCameraPose(const Scenario& s) {
  const auto& m = s.cameras.base.mount_xyz_m;
  const Eigen::Isometry3d X_WB = RobotBasePose(s);
  const Eigen::Vector3d eye = X_WB * Eigen::Vector3d(m[0], m[1], m[2]);
  const double tilt = s.cameras.base.tilt_deg * M_PI / 180.0;
  const Eigen::Vector3d forward = X_WB.linear() * Eigen::Vector3d(0.0, std::cos(tilt), -std::sin(tilt));
  return LookAt(eye, eye + forward);
}

Eigen::Isometry3d WristViewPose(const Scenario& s, const Eigen::Vector3d& target,
                                double distance) {
  Eigen::Vector3d from = ArmShoulder(s) - target;
  from.z() *= 0.5;  // keep the view fairly level
  return LookAt(target + from.normalized() * distance, target);
}

}  // namespace pomona
