#pragma once

// Pinhole camera model, OpenCV conventions: optical frame C with x right, y down, z forward;
// pixel (u, v) with u along columns, v along rows, pixel centres at integer coordinates.

#include <Eigen/Geometry>

namespace pomona {

struct CameraIntrinsics {
  double fx = 0.0, fy = 0.0;  // focal lengths, px
  double cx = 0.0, cy = 0.0;  // principal point, px
  int width = 0, height = 0;  // image size, px

  // Square pixels, principal point at the image centre, horizontal field of view in radians.
  // Throws std::invalid_argument for a non-positive size or a field of view outside (0, pi).
  static CameraIntrinsics FromHorizontalFov(int width, int height, double hfov_rad);

  // Pixel of a point in the camera frame (z > 0 assumed).
  Eigen::Vector2d Project(const Eigen::Vector3d& p_C) const {
    return {fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy};
  }
  // Point in the camera frame at depth z (along the optical axis) seen at pixel (u, v).
  Eigen::Vector3d Backproject(double u, double v, double z) const {
    return {(u - cx) / fx * z, (v - cy) / fy * z, z};
  }
};

// Optical frame of a camera at `eye` looking at `target` with image "up" towards `up` (so the
// image y axis points away from it). Throws std::invalid_argument if eye == target or the view
// direction is parallel to `up`.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace pomona
