#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "common/camera.h"
#include "common/image.h"

namespace pomona {

// Instance-id image values for everything that is not a fruit (fruit use their ids, 1 - 59999).
namespace instance {
constexpr std::uint16_t kSky = 0;
constexpr std::uint16_t kMaxFruit = 59999;
constexpr std::uint16_t kWood = 60001;     // branches and spurs
constexpr std::uint16_t kLeaf = 60002;
constexpr std::uint16_t kTrellis = 60003;  // posts and wires
constexpr std::uint16_t kGround = 60004;
constexpr std::uint16_t kRobot = 60005;
constexpr std::uint16_t kBackdrop = 60006;  // drawn around the section, never simulated (sim/backdrop.h)
}  // namespace instance

// The simulator's ground truth of one fruit seen in a frame (oracle perception only).
struct FruitTruth {
  int id = 0;                                           // instance id
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();   // m, world
  double radius = 0.0;                                  // m
  Eigen::Vector3d approach_W = Eigen::Vector3d::UnitY();  // ground-truth grasp approach (unit)
};

// One aligned RGB-D capture. Perception must use only rgb, depth, the intrinsics and the pose;
// `instances` and `truth` are the simulator's ground truth (for datasets and oracle perception).
struct RgbdFrame {
  std::string camera;                 // "base" or "wrist"
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // optical frame in the world
  Image<std::uint8_t> rgb;            // 3 channels, sRGB
  Image<float> depth;                 // metres along the optical axis, 0 = no depth
  Image<std::uint16_t> instances;     // ids as in `instance` above
  std::vector<FruitTruth> truth;      // filled only where a simulator labels the frame
};

}  // namespace pomona
