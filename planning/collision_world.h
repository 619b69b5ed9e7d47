#pragma once

// Collision checking for planning with FCL: the arm's links (the RobotModel's collision shapes,
// padded), the gripper at its open pose, against an OctoMap of obstacles (occupied voxels only)
// and known boxes of the robot's own world (ground, platform, pedestal, bin). Frames: everything
// in the arm base frame B. The planner never sees the simulator's ground truth: the octree comes
// from points (perception's map, or point sets in tests and benchmarks).
//
// Self-collision: pairs of links joined by a joint, and pairs in contact in every one of 200
// seeded random configurations (shapes that overlap by construction), are excluded; computed
// at construction, not listed by hand. Checks are const and thread-safe.

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "common/robot_model.h"
#include "planning/ur5_ik.h"

namespace octomap {
class OcTree;
}

namespace pomona {

struct AllowedRegion {
  // A capsule in B whose obstacle points are ignored: the target fruit and what the gripper must
  // touch on its way in (its pad shell, its stem and spur).
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), p1 = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

class CollisionWorld {
 public:
  // `arm_tip` ends the 6-joint arm chain; other links fixed below it (the gripper) move with it
  // at `gripper_open` (finger joint angles, rad). `padding` inflates every robot shape (m)
  // against obstacles; between the robot's own parts the padding is at most 1 cm.
  CollisionWorld(const RobotModel& model, double padding = 0.01,
                 const std::string& arm_tip = "tool0", double gripper_open = -0.3);
  ~CollisionWorld();

  // Rebuilds the obstacle octree from points in B at `resolution` m, leaving out the points
  // inside `allowed`; `always` are added wherever they lie.
  void SetObstaclePoints(const std::vector<Eigen::Vector3d>& points, double resolution,
                         const std::vector<AllowedRegion>& allowed = {},
                         const std::vector<Eigen::Vector3d>& always = {});
  // A known object of the robot's world (a box, cylinder or sphere; its X_LS is its pose in B),
  // e.g. the parts of RobotBaseShapes or the ground.
  void AddShape(const CollisionShape& shape);
  // The robot's own world: the static parts of `base` and the ground `arm_height` m below B.
  void AddRobotSurroundings(const RobotBase& base, double arm_height);
  // A grasped fruit: a sphere of `radius` at `offset` in the arm tip's frame, checked as part of
  // the robot (against obstacles, not against the gripper). radius 0 detaches it.
  void AttachSphere(double radius, const Eigen::Vector3d& offset);

  // True when q (6 joint angles, rad) is within limits and free of collisions.
  bool IsValid(const Vector6d& q) const;
  // What makes q invalid ("link3 - link1", "link5 - obstacles", "joint 3 limit"), "" if valid.
  std::string Explain(const Vector6d& q) const;
  // Smallest distance between the robot and any obstacle at q (m; 0 when in collision).
  double Clearance(const Vector6d& q) const;
  // The points (B) farther than `margin` (m) from every robot shape at q: removes the robot's
  // own arm and gripper from depth points before they go into the obstacle map.
  std::vector<Eigen::Vector3d> RemoveRobotPoints(const Vector6d& q, const std::vector<Eigen::Vector3d>& points,
                                                 double margin) const;
  // For each point (B), whether it lies within `margin` of the robot as a camera sees it at q:
  // its visual shapes (a mesh by the box of its vertices, CollisionShape::mesh_bounds) and its
  // collision shapes, which may be far smaller (the UR5's joint housings stand up to 14 cm out
  // of its links' collision cylinders).
  std::vector<bool> OnSeenRobot(const Vector6d& q, const std::vector<Eigen::Vector3d>& points, double margin) const;
  // Names of the link pairs whose self-collision is not checked.
  std::vector<std::pair<std::string, std::string>> excluded_pairs() const;
  size_t occupied_voxels() const;
  const Vector6d& lower() const { return lower_; }
  const Vector6d& upper() const { return upper_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Vector6d lower_, upper_;
};

}  // namespace pomona
