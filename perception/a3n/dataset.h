#pragma once

// Reading a dataset written by `pomona dataset` (layout in sim/dataset_writer.h) back into
// RgbdFrames and per-fruit labels, for training and evaluating perception. No torch here.

#include <Eigen/Geometry>
#include <array>
#include <map>
#include <string>
#include <vector>

#include "common/rgbd_frame.h"

namespace pomona::a3n {

struct FruitLabel {
  int id = 0;                          // instance id in the mask image
  std::array<int, 4> box{0, 0, 0, 0};  // visible-mask box x, y, w, h, px
  Eigen::Vector3d centre_C = Eigen::Vector3d::Zero();    // m, camera frame
  Eigen::Vector3d approach_C = Eigen::Vector3d::UnitZ(); // unit, camera frame
  std::array<double, 3> euler{0.0, 0.0, 0.0};            // the paper's angles, rad
  double distance_m = 0.0;
  double visible_fraction = 0.0;  // as labelled: visible / unoccluded pixels
  int visible_pixels = 0;
  double grasp_clearance_m = -1.0;  // the labelled approach's clearance (-1: not recorded)
};

struct FrameLabel {
  int index = 0;
  std::string split, camera;
  std::string condition = "nominal";  // the light and camera it was written under
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  std::vector<FruitLabel> fruits;
};

class DatasetReader {
 public:
  // Throws std::invalid_argument when DIR holds no Pomona dataset (dataset.json missing or of
  // another format) or its labels are unreadable.
  explicit DatasetReader(const std::string& dir);

  const std::string& dir() const { return dir_; }
  // Indices of the finished frames in `split` ("" = all), ascending.
  std::vector<int> Frames(const std::string& split = "") const;
  const FrameLabel& Label(int index) const;
  // The frame's images (rgb, depth in m with 0 = none, instance ids) and its pose; `truth` holds
  // the labelled fruit's centres and approaches in the world. Throws std::runtime_error naming a
  // missing or corrupt image. Without `with_depth` the depth image is not read (left empty).
  RgbdFrame LoadFrame(int index, bool with_depth = true) const;

 private:
  std::string dir_;
  std::map<int, FrameLabel> labels_;  // the finished frames, by index
};

}  // namespace pomona::a3n
