#pragma once

// Which fruit a harvest could pick, for reporting only (FruitRecord::reachable): whether the
// fruit's true grasp has a collision-free IK solution against the true obstacles of the world,
// which the harvest loop never sees.

#include <Eigen/Geometry>
#include <vector>

#include "common/robot_model.h"
#include "planning/collision_world.h"
#include "planning/ur5_ik.h"
#include "sim/orchard.h"

namespace pomona {

class Reachability {
 public:
  struct Result {
    bool pre_grasp = false;  // the pre-grasp pose, as the planner's map would hold the obstacles
    bool grasp = false;      // and the grasp pose itself, against the true wood
  };

  // The orchard's wood, posts and wires and the robot's static parts, in the arm base frame B
  // (the arm base at X_WB); `resolution` and `padding` are the planner's (map.resolution,
  // planner.padding_m), `gripper_open` its finger angle when open.
  Reachability(const RobotModel& model, const Orchard& orchard, const Eigen::Isometry3d& X_WB,
               const RobotBase& base, double resolution, double padding, double gripper_open);

  // A fruit of radius r at c grasped along approach a (unit, gripper to fruit), both in B:
  // the pre-grasp pose against the obstacles at `resolution`, the planner's padding and its
  // allowed regions; and, if that holds, the grasp pose, the open gripper round the fruit,
  // against the wood within kNeighbourhood of the fruit at kFineResolution, unpadded, only the
  // fruit (and half a fine voxel) and its stem column allowed. IK seeded at `seed`.
  Result Check(const Eigen::Vector3d& c, const Eigen::Vector3d& a, double r, const Vector6d& seed);

  static constexpr double kFineResolution = 0.005;  // m
  static constexpr double kNeighbourhood = 0.3;     // m round the fruit: the gripper and wrist

 private:
  Ur5Ik ik_;
  CollisionWorld coarse_, fine_;
  std::vector<Eigen::Vector3d> points_, fine_points_;
  double resolution_, padding_;
};

}  // namespace pomona
