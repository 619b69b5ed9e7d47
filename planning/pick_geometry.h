#pragma once

// Poses of a pick shared by the harvest loop and the oracle pick: the tool pose along an
// approach, the distances of the grasp and pre-grasp poses, and the arm's home configuration.

#include <Eigen/Geometry>
#include <vector>

#include "planning/collision_world.h"
#include "planning/ur5_ik.h"

namespace pomona {

constexpr double kPreGraspDistance = 0.15;  // m from the grasp pose back along the approach
constexpr double kPalmToFruit = 0.035;      // m, flange to the fruit's surface when grasped
constexpr double kPadShell = 0.02;          // m round the fruit where the finger pads close

// Tool (flange) pose with its z axis along `approach` and its x axis as far down as it can
// point, so that no finger sits over the stem.
Eigen::Isometry3d GraspToolPose(const Eigen::Vector3d& flange, const Eigen::Vector3d& approach);

// The tool poses of a pick of a fruit of radius r at centre c along approach a (unit, from the
// gripper to the fruit), all in one frame.
struct PickPoses {
  Eigen::Isometry3d grasp, pre_grasp;
  // Obstacles the gripper may touch, each region `margin` wider (the robot's padding and half a
  // voxel's diagonal): the fruit and a `shell` round it where the finger pads close, and its
  // stem and spur, a column 2.5 cm in radius from the centre up to 6.5 cm above the fruit (the
  // longest stem plus the longest spur). Wood anywhere else, however close, stays an obstacle.
  std::vector<AllowedRegion> allowed;
};
PickPoses PickPosesFor(const Eigen::Vector3d& c, const Eigen::Vector3d& a, double r, double margin,
                       double shell = kPadShell, double roll = 0.0);

// The gripper's turn about the approach (rad, added to GraspToolPose's; within kMaxFingerRoll,
// so the stem stays in the gap between the upper two fingers) that leaves the fewest of
// `obstacles` in the open fingers' way when grasping a fruit of radius r at c along a: points
// from the fruit's radius to kFingerReach off the axis, from the palm to past the fruit's
// centre along it, within a finger's half-width plus `margin` of one of the three fingers'
// planes. Ties go to the smaller turn; no obstacle there, no turn. The map's leaves there are in
// the pick's allowed regions, so the planner does not see them.
constexpr double kMaxFingerRoll = 30.0 * M_PI / 180.0;
constexpr double kFingerReach = 0.07;  // m off the approach axis, an open fingertip and then some
double FingerRoll(const Eigen::Vector3d& c, const Eigen::Vector3d& a, double r,
                  const std::vector<Eigen::Vector3d>& obstacles, double margin);
// How far a voxel of a map of `resolution` m leaves reaches beyond its centre point, plus the
// robot's `padding` m: the margin for the allowed regions, and for clearing the space the robot is in.
inline double VoxelMargin(double resolution, double padding) { return padding + 0.87 * resolution; }

// A folded pose facing the row (+y of the arm base), found by IK.
Vector6d HomeConfiguration(const Ur5Ik& ik);

// Where the arm parks while the base camera scans: reaching out sideways (+x of the arm base)
// and down, below the camera's view of the row.
Vector6d ScanConfiguration();

}  // namespace pomona
