#pragma once

// The harvest loop over the Robot port: scan, map, track, plan and pick until every target is
// picked or given up. It sees the world only through Robot (joint states, trajectories, gripper,
// camera frames), so the same loop can drive a real arm.
//
// Strategies (strategy.kind):
//   global           one base-camera frame; every fruit is picked from those estimates.
//   local            a sweep of sixteen wrist-camera views over the workspace, top down: four
//                    along the top row looking 60 deg down on the space in front of the arm,
//                    then a 4 x 3 grid facing the row, 5 cm in front of the arm, or 15 or 30 cm
//                    where the arm cannot take the view there; picks from their fused estimates.
//   global_to_local  the base-camera frame gives the targets and the first map, and four wrist
//                    views along the local sweep's top row add the upper canopy the base camera
//                    does not see (and any fruit there); before each pick
//                    the wrist camera is moved to view_distance_m from the target along its
//                    estimated approach, and that frame refines the estimate and the map (a
//                    target a neighbour's close view already saw from within 0.2 m of that
//                    distance and 30 deg of its approach is not looked at again).
// The planner's obstacles: the OctoMap's occupied leaves, the known lines (HarvestSetup: the
// trellis wires), the fruit seen and not yet picked (but not the target and its cluster), and
// the robot's own parts; during a pick the target,
// the shell where the pads close and its stem column are allowed (PickPosesFor), and so is thin
// wood (with map.line_points on; WorkspaceMap::Thin) within 0.25 m of the target: the twigs a
// fruit hangs among, which the fingers brush aside.
// Each frame: the detector's fruit; the obstacle pixels less the robot's own at the capture's
// joint state (by its visual shapes, and 2 px round them: WithoutRobot), as points cut to the
// arm's reach + 0.35 m, go into the OctoMap from the camera's origin. The grasp estimator gets
// each fruit's points and the frame's obstacle points within 0.3 m of it that lie in occupied
// leaves of the map (stray pixels, and whatever another view saw through, mislead it), whose
// depth their neighbouring obstacle pixels share (no flying pixels) and that lie off every
// fruit the frame's detections fitted (their shaded rims); the estimates are made again once
// those spheres are known. Then the tracker (the nearest view wins).
// Target order: nearest and lowest first, (horizontal distance to the shoulder) + 0.3 z
// ascending, so the fruit in front are out of the way before the arm reaches deeper; or a
// policy's, through Callbacks::choose (the Python HarvestEnv).
// A pick: the estimated approach, or the nearest one within 45 deg of it whose pre-grasp
// configuration and straight approach are free (first with wood in the pads' shell counted,
// then not), the gripper turned about each by up to 30 deg to leave the fewest map leaves and
// neighbours in its open fingers' way (FingerRoll: the planner ignores them there); plan to that
// configuration, straight approach (guarded when strategy.guard_force_n > 0: after a protective
// stop the arm backs out along its motion and tries another approach, over 20 deg from those
// that touched, three in all), close (strategy.grasp_close_s), pull back along the approach
// turning the wrist by strategy.pull_twist_deg and on without stopping to the next of nine spots
// over the bin (planned from the pull's end with the fruit attached, the gripper down or tilted
// up to 50 deg), open wide (GripperCommand::kRelease), and shake a stuck fruit loose. Moves plan
// to the nearest collision-free goal configuration first, then to any. A target whose planning
// fails is tried again (strategy.max_attempts in all), from the arm's side: the approach turned
// by up to 45 deg towards the line from the shoulder to the fruit; one that was grasped at, or
// has run out of tries, is closed in the tracker. docs/harvest.md gives the measurements behind
// these choices.

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/outcome.h"
#include "common/robot.h"
#include "common/robot_model.h"
#include "common/scenario.h"
#include "perception/detector.h"
#include "perception/fruit_tracker.h"
#include "perception/grasp_estimator.h"
#include "perception/workspace_map.h"
#include "planning/collision_world.h"
#include "planning/motion_planner.h"
#include "planning/pick_geometry.h"

namespace pomona {

struct HarvestSetup {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // the arm base in the world
  RobotBase base;                                           // its static parts, arm base frame
  // Obstacles known before any frame (map.known_wires: the trellis wires), as straight lines
  // from a to b in the world; the planner avoids them like the map's leaves.
  struct Line {
    Eigen::Vector3d a_W, b_W;
  };
  std::vector<Line> known_lines;
};

struct PickAttempt {
  int track = 0;
  int attempt = 1;          // 1 for the first try of this target
  GraspEstimate estimate;   // what was aimed at
  PickStatus status = PickStatus::kNoPath;
  std::string detail;
  std::vector<Vector6d> path;  // the planned transit to the pre-grasp pose (for drawing)
  // Simulated seconds of this attempt's motions and gripper waits, by phase: view (the move to
  // the close view), transit, approach, close, pull_carry (the pull running on to the bin),
  // release, shake; only those it had.
  std::map<std::string, double> phase_s;
  double plan_wall_time_s = 0.0;  // wall-clock seconds its motion planning took
};

// A target open for picking, as a policy choosing in the loop's place sees it.
struct PickCandidate {
  const TrackedFruit* fruit = nullptr;
  int attempts = 0;  // picks tried on it so far
};

// A policy's choice of the next pick: the target's track, and a turn of its estimated approach
// (TurnApproach: two angles, rad, at most kApproachCone in all); the pick then searches its
// approaches about the turned one as it does about the estimate.
struct PickChoice {
  int track = 0;
  Eigen::Vector2d offset_rad = Eigen::Vector2d::Zero();
};

class HarvestLoop {
 public:
  struct Callbacks {
    std::function<double()> clock;                        // simulated s, for the time limit
    std::function<void(const RgbdFrame&)> frame;          // each frame captured
    std::function<void(const PickAttempt&)> pick_start;   // planned, before its motion
    std::function<void()> grasping;                       // at the fruit, before closing
    std::function<void()> closed;                         // the gripper closed on it
    std::function<void(const PickAttempt&)> pick_end;     // after it
    std::function<void()> rescan;                         // looking again once the targets are done
    // Which fruit seen may be picked (all when empty): one chosen pick. The others stay open.
    std::function<bool(const GraspEstimate&)> pick_only;
    // The next pick in the loop's place (empty: the loop's own order), from the open targets
    // (never empty), ordered by track id; `suggested` indexes the loop's own choice. Throws
    // std::invalid_argument for a track that is not open.
    std::function<PickChoice(const std::vector<PickCandidate>& open, size_t suggested)> choose;
  };

  // The robot, model and IK must outlive the loop; the robot starts where it is.
  HarvestLoop(Robot& robot, Detector& detector, GraspEstimator& estimator, const RobotModel& model,
              const Ur5Ik& ik, const Scenario& scenario, const HarvestSetup& setup);

  void Run(const Callbacks& callbacks);

  const WorkspaceMap& map() const { return map_; }
  // Every fruit seen, by track id: its best estimate (picked and given-up ones included).
  const std::map<int, GraspEstimate>& seen() const { return seen_; }
  const std::vector<PickAttempt>& attempts() const { return attempts_; }
  // Targets never tried because the episode's time limit was reached.
  const std::vector<GraspEstimate>& timed_out() const { return timed_out_; }

 private:
  void Observe(const RgbdFrame& frame, const Vector6d& q_capture);
  // Of `pixels`, those with depth that are not the robot's own at the capture's q (kSelfMargin,
  // kSelfRing).
  std::vector<int> WithoutRobot(const RgbdFrame& frame, const Vector6d& q_capture, const std::vector<int>& pixels) const;
  // Plans and moves; returns "" or what stopped it.
  std::string MoveToPose(const Eigen::Isometry3d& X_BT, const std::vector<AllowedRegion>& allowed = {});
  // To the goal configuration nearest the arm's that is collision-free, else to any of them.
  std::string MoveToNearest(const std::vector<Vector6d>& goals, const std::vector<AllowedRegion>& allowed = {});
  // The same plan from q0, against the obstacles world_ holds now.
  PlanResult PlanToNearest(const Vector6d& q0, const std::vector<Vector6d>& goals) const;
  // Configurations near q0 that hold a fruit's centre (`held` m along the tool axis) at `spot`
  // over the bin.
  std::vector<Vector6d> ReleaseConfigurations(const Eigen::Vector3d& spot, double held, const Vector6d& q0) const;
  // Times and runs a path, its duration counted to phase_; with guard_force_n > 0 it stops at
  // rigid contact over that force (Robot::ExecuteGuarded) and returns false.
  bool Execute(const std::vector<Vector6d>& path, double speed, double guard_force_n = 0.0);
  // Sets the gripper, waiting `settle_s` (counted to `phase`).
  void Grip(GripperCommand command, double settle_s, const char* phase);
  // One pick, in four steps: choose the approach, transit and approach, pull and carry to the
  // bin, release there.
  PickAttempt Pick(const TrackedFruit& target, int attempt);
  struct PickContext;
  enum class Reach { kAtFruit, kStopped, kFailed };  // how a transit and approach ended
  PickPoses PosesAlong(const PickContext& p, const Eigen::Vector3d& d, double shell) const;
  // The pre-grasp configuration of the first free approach direction (and its poses in p), or
  // none.
  std::vector<Vector6d> ChooseApproach(PickContext& p, const Vector6d& q0);
  // Plans to the pre-grasp pose and moves on straight into the grasp; kStopped after a
  // protective stop and backing out, kFailed (with out's status) when planning failed.
  Reach TransitAndApproach(PickContext& p, const std::vector<Vector6d>& pre_goal, PickAttempt& out);
  // Pulls, twisting, and carries the fruit over the bin; false when the gripper does not hold it
  // there. `carry_failure` says why no path to the bin was found, if none was.
  bool PullAndCarry(const PickContext& p, const TrackedFruit& target, std::string& carry_failure);
  // Opens the gripper wide over the bin and shakes a fruit stuck in it loose.
  void Release();
  // Wrist views facing the row at height z (arm base frame) at the sweep's four columns in turn
  // (x -0.45 to 0.45 m, or the other way from the scan pose's side, +x), 5 cm in front of the
  // arm, else 15 or 30 cm where the arm cannot take the view there; looking `look_down` rad
  // below the horizontal.
  void Sweep(double z, bool from_scan_side, double look_down = 0.0);
  bool InReach(const Eigen::Vector3d& p_W) const;
  // The tracker's open targets that cb_.pick_only accepts.
  std::vector<const TrackedFruit*> OpenTargets() const;
  // The map's obstacles in B, but thin wood within `spare_radius` of `spare` (world;
  // WorkspaceMap::OccupiedCentres).
  std::vector<Eigen::Vector3d> ObstaclesInBase(const Eigen::Vector3d& spare = Eigen::Vector3d::Zero(),
                                               double spare_radius = 0.0) const;
  std::vector<Eigen::Vector3d> FruitInBase(int except = 0) const;
  std::vector<Eigen::Vector3d> known_B_;  // setup_.known_lines as points every half leaf, in B

  Robot& robot_;
  Detector& detector_;
  GraspEstimator& estimator_;
  const Ur5Ik& ik_;
  const Scenario& s_;
  HarvestSetup setup_;
  Eigen::Isometry3d X_BW_;
  Eigen::Vector3d shoulder_B_, shoulder_W_;  // the shoulder joint's centre (d1 above B)
  PlannerOptions options_;                   // from planner.*
  CollisionWorld world_;
  MotionPlanner planner_;
  WorkspaceMap map_;
  FruitTracker tracker_;
  Eigen::VectorXd vmax_, amax_;
  Callbacks cb_;
  std::map<int, GraspEstimate> seen_;
  std::vector<PickAttempt> attempts_;
  std::vector<GraspEstimate> timed_out_;
  std::set<int> picked_;  // tracks taken to the bin
  std::string phase_ = "move";             // what Execute's motions count as
  std::map<std::string, double> phase_s_;  // the attempt under way's phases
  mutable double plan_wall_s_ = 0.0;       // and its planning's wall-clock time
};

}  // namespace pomona
