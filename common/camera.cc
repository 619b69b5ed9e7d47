#include "common/camera.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pomona {

CameraIntrinsics CameraIntrinsics::FromHorizontalFov(int width, int height, double hfov_rad) {
  if (width <= 0 || height <= 0 || !(hfov_rad > 0.0 && hfov_rad < M_PI)) {
    throw std::invalid_argument("CameraIntrinsics: bad size " + std::to_string(width) + " x " +
                                std::to_string(height) + " or field of view " +
                                std::to_string(hfov_rad) + " rad");
  }
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 0.5 * width / std::tan(0.5 * hfov_rad);
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = target - eye;
  if (z.norm() < 1e-9) throw std::invalid_argument("LookAt: eye and target coincide");
  const Eigen::Vector3d zn = z.normalized();
  const Eigen::Vector3d x = zn.cross(up);
  if (x.norm() < 1e-6) throw std::invalid_argument("LookAt: view direction parallel to up");
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = x.normalized();
  X_WC.linear().col(2) = zn;
  X_WC.linear().col(1) = zn.cross(x.normalized());
  X_WC.translation() = eye;
  return X_WC;
}

}  // namespace pomona
