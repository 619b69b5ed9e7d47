#pragma once

// What perception hands to planning: fruit detections in an image and grasp estimates in the
// world. Free of OpenCV and OctoMap so that the planning layer can include it.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace pomona {

// One fruit instance in an RgbdFrame.
struct Detection {
  std::array<int, 4> box{0, 0, 0, 0};  // x, y, w, h in px
  std::vector<int> pixels;             // mask: pixel indices y * width + x
  double score = 0.0;                  // in [0, 1]
  int label = 0;                       // the simulator's instance id (oracle detector only), else 0
};

// A fruit's centre and the gripper's approach direction, world frame.
struct GraspEstimate {
  bool ok = false;                      // false: too few points to estimate anything
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();     // m
  Eigen::Vector3d approach_W = Eigen::Vector3d::UnitY();  // unit, from the gripper to the fruit
  double radius = 0.0;                  // m
  std::array<double, 3> euler{0.0, 0.0, 0.0};  // the paper's angles in the camera frame, rad
  double view_distance_m = 0.0;         // camera to centre when estimated
  std::string camera;                   // which camera's frame it came from
  Eigen::Vector3d camera_W = Eigen::Vector3d::Zero();  // that camera's position, m
  double score = 0.0;                   // the detection's confidence, [0, 1]
};

}  // namespace pomona
