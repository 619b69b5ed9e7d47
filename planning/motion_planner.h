#pragma once

// Collision-free arm motions with OMPL geometric planners, chosen by name, against a
// CollisionWorld. Goals are tool poses: every IK solution of the pose is a goal state. Straight
// Cartesian segments (the final approach and the retreat) are solved by IK with joint continuity
// and collision-checked. Results are statuses, never exceptions.
//
// Determinism: OMPL's random numbers are process-wide; call MotionPlanner::Seed before the
// planners are made and set an iteration limit: the same seed and queries in the same order then
// give the same paths.

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/scenario.h"
#include "planning/collision_world.h"
#include "planning/ur5_ik.h"

namespace pomona {

enum class PlanStatus {
  kPlanned,
  kNoIk,              // the goal pose has no IK solution within the joint limits
  kStartInCollision,
  kGoalInCollision,   // every IK solution of the goal collides
  kTimeout,           // no path within the time or iteration limit
  kCartesianBlocked,  // a straight segment has a point without IK, a joint jump or a collision
};
const char* ToString(PlanStatus status);

struct PlannerOptions {
  std::string name = "RRTConnect";  // see MotionPlanner::PlannerNames()
  double time_limit_s = 1.0;
  int max_iterations = 0;           // planner iterations; 0 = no limit (tests set one)
  std::map<std::string, std::string> params;  // OMPL planner parameters, e.g. {"range", "0.5"}
  bool simplify = true;             // shortcut and smooth the path
  double interpolation_step_rad = 0.05;  // largest joint step between output waypoints

  // The scenario's planner.* keys: name, limits and, when set, the extension range.
  static PlannerOptions From(const PlannerConfig& config);
};

struct PlanResult {
  PlanStatus status = PlanStatus::kTimeout;
  std::vector<Vector6d> path;       // start to goal, joint angles, rad
  double planning_time_s = 0.0;
  int goal_candidates = 0;          // IK solutions that were valid goals
  std::string detail;               // what blocked a failed query
  bool ok() const { return status == PlanStatus::kPlanned; }
};

class MotionPlanner {
 public:
  // Throws std::invalid_argument for an unknown planner name at Plan time (named in the message).
  MotionPlanner(const CollisionWorld& world, const Ur5Ik& ik);

  PlanResult PlanToPose(const Vector6d& start, const Eigen::Isometry3d& X_BT,
                        const PlannerOptions& options) const;
  PlanResult PlanToConfigurations(const Vector6d& start, const std::vector<Vector6d>& goals,
                                  const PlannerOptions& options) const;
  // The flange in a straight line from FK(start) to X_BT (orientation slerped), a waypoint every
  // `step_m`, each collision-free, with no joint moving more than 0.2 rad between waypoints.
  PlanResult CartesianSegment(const Vector6d& start, const Eigen::Isometry3d& X_BT,
                              double step_m = 0.01) const;

  // `goal` with each joint moved to its 2 pi-equivalent nearest `start` where that lies within
  // the joint limits: the configuration a plan from `start` ends in (PlanToConfigurations does
  // this to every goal before it checks it).
  Vector6d NearestEquivalent(const Vector6d& start, Vector6d goal) const;

  static const std::vector<std::string>& PlannerNames();
  // Seeds OMPL's process-wide random numbers: the planners made after the call draw from this
  // seed; planners made before it keep what they had.
  static void Seed(std::uint64_t seed);
  // True when every configuration along the straight joint-space segment a -> b is valid
  // (checked every 0.02 rad).
  bool SegmentValid(const Vector6d& a, const Vector6d& b) const;

  // rad per joint, the farthest PlanToConfigurations nudges an invalid start to a valid one.
  static constexpr double kNudge = 0.05;

 private:
  // A valid configuration within kNudge of q on every joint, the first of seeded tries at
  // growing distances; none when q is deep in collision.
  std::optional<Vector6d> ValidNear(const Vector6d& q) const;
  const CollisionWorld& world_;
  const Ur5Ik& ik_;
};

}  // namespace pomona
