#include "planning/harvest_loop.h"

#include <algorithm>
#include <cmath>

#include "common/grasp_geometry.h"
#include "perception/point_cloud.h"
#include "planning/pick_geometry.h"
#include "planning/trajectory_timing.h"

namespace pomona {
namespace {

constexpr double kNeighbourhood = 0.3;   // m, obstacle points handed to the grasp estimator
constexpr double kMapMargin = 0.35;      // m beyond the reach that the map keeps
constexpr double kApproachSpeed = 1.0;   // fraction of the joint limits on the final approach
constexpr double kPullSpeed = 1.0;       // and on the pull
constexpr double kClusterRadius = 0.15;  // m, fruit this close to the target are its cluster
constexpr double kTwistAngle = M_PI / 2.0;  // rad the wrist turns during the pull
// m, the flange over the bin's rim at release: the fingertips stay clear of a pile in it (at
// 0.12 m they struck the pile and flung fruit out: 10 of 108 harvested fruit lost, 10 episodes).
constexpr double kReleaseHeight = 0.22;
constexpr size_t kCandidateStride = 8;      // every 8th of ApproachCandidates' 240 (30 tried)
constexpr double kShakeAngle = 1.0;         // rad the wrist turns to shake a stuck fruit loose

}  // namespace

HarvestLoop::HarvestLoop(Robot& robot, Detector& detector, GraspEstimator& estimator, const RobotModel& model,
                         const Ur5Ik& ik, const Scenario& s, const HarvestSetup& setup)
    : robot_(robot),
      detector_(detector),
      estimator_(estimator),
      ik_(ik),
      s_(s),
      setup_(setup),
      X_BW_(setup.X_WB.inverse()),
      shoulder_B_(0.0, 0.0, ik.dh().d1),
      shoulder_W_(setup.X_WB * shoulder_B_),
      options_(PlannerOptions::From(s.planner)),
      world_(model, s.planner.padding_m, "tool0", s.gripper.open_angle_rad),
      planner_(world_, ik),
      map_(s.map.resolution, s.map.max_range_m, s.map.min_points),
      vmax_(6),
      amax_(6) {
  world_.AddRobotSurroundings(setup_.base, setup_.X_WB.translation().z());
  const KinematicChain arm = model.Chain(model.root(), "tool0");
  for (int k = 0; k < 6; ++k) {
    vmax_[k] = arm.joints[arm.moving[k]]->velocity;
    amax_[k] = M_PI;  // UR5: 180 deg/s^2 (FACTS: UR5)
  }
}

bool HarvestLoop::InReach(const Eigen::Vector3d& p_W) const {
  return (p_W - shoulder_W_).norm() <= s_.robot.reach_m;
}

std::vector<Eigen::Vector3d> HarvestLoop::ObstaclesInBase() const {
  std::vector<Eigen::Vector3d> out = map_.OccupiedCentres();
  for (Eigen::Vector3d& p : out) p = X_BW_ * p;
  // Where the robot is now is free, whatever noise or a swinging branch left in the map.
  return world_.RemoveRobotPoints(robot_.JointPositions(), out, VoxelMargin(s_.map.resolution, s_.planner.padding_m));
}

void HarvestLoop::Observe(const RgbdFrame& frame, const Vector6d& q) {
  if (cb_.frame) cb_.frame(frame);
  const std::vector<Detection> fruit = detector_.Detect(frame);
  // Obstacles: 1 cm points within the map's reach, without the robot's own shapes.
  Points obstacles = Neighbourhood(
      VoxelDownsample(BackProject(frame, detector_.ObstaclePixels(frame, fruit, s_.map.ignore_foliage)), 0.01),
      shoulder_W_, s_.robot.reach_m + kMapMargin);
  for (Eigen::Vector3d& p : obstacles) p = X_BW_ * p;
  obstacles = world_.RemoveRobotPoints(q, obstacles, 0.03);
  for (Eigen::Vector3d& p : obstacles) p = setup_.X_WB * p;
  map_.Insert(obstacles, frame.X_WC.translation());

  for (const Detection& d : fruit) {
    GraspInput in;
    in.frame = &frame;
    in.detection = &d;
    in.fruit_W = BackProject(frame, d.pixels);
    if (in.fruit_W.size() < 8) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : in.fruit_W) mean += p;
    mean /= static_cast<double>(in.fruit_W.size());
    in.obstacles_W = Neighbourhood(obstacles, mean, kNeighbourhood);
    const GraspEstimate e = estimator_.Estimate(in);
    if (!e.ok || !InReach(e.centre_W)) continue;
    const int id = tracker_.Update(e);
    seen_[id] = tracker_.Find(id)->best;
  }
}

void HarvestLoop::Execute(const std::vector<Vector6d>& path, double speed) {
  std::vector<Eigen::VectorXd> waypoints(path.begin(), path.end());
  TimingOptions timing;
  timing.dt = 1.0 / s_.physics.rate_hz;
  robot_.Execute(TimeOptimalTrajectory(waypoints, speed * vmax_, speed * amax_, timing));
}

std::vector<Eigen::Vector3d> HarvestLoop::FruitInBase(int except) const {
  const TrackedFruit* target = except ? tracker_.Find(except) : nullptr;
  // The fruit still hanging block the arm as wood does (an arm or gripper swinging through them
  // knocks them off), even in a pick's allowed regions: the leaf at each one's centre (a soft finger may
  // brush the rest of a neighbour).
  std::vector<Eigen::Vector3d> out;
  for (const TrackedFruit& t : tracker_.tracks()) {
    if (t.id == except || picked_.count(t.id)) continue;
    // The target's own cluster is left out: its fingers part them.
    if (target && (t.best.centre_W - target->best.centre_W).norm() < kClusterRadius) continue;
    out.push_back(X_BW_ * t.best.centre_W);
  }
  return world_.RemoveRobotPoints(robot_.JointPositions(), out, VoxelMargin(s_.map.resolution, s_.planner.padding_m));
}

std::string HarvestLoop::MoveToPose(const Eigen::Isometry3d& X_BT, const std::vector<AllowedRegion>& allowed) {
  world_.SetObstaclePoints(ObstaclesInBase(), s_.map.resolution, allowed, FruitInBase());
  const Vector6d q0 = robot_.JointPositions();
  // The nearest collision-free IK solution first (a path to a far one, e.g. with the wrist
  // flipped, is long), then all of them.
  PlanResult r;
  for (const Vector6d& g : ik_.Solve(X_BT, q0)) {
    if (!world_.IsValid(g)) continue;
    r = planner_.PlanToConfigurations(q0, {g}, options_);
    break;
  }
  if (!r.ok()) r = planner_.PlanToPose(q0, X_BT, options_);
  if (!r.ok()) return std::string(ToString(r.status)) + ": " + r.detail;
  Execute(r.path, 1.0);
  return "";
}

std::string HarvestLoop::MoveTo(const Vector6d& q) {
  world_.SetObstaclePoints(ObstaclesInBase(), s_.map.resolution, {}, FruitInBase());
  const PlanResult r = planner_.PlanToConfigurations(Vector6d(robot_.JointPositions()), {q}, options_);
  if (!r.ok()) return std::string(ToString(r.status)) + ": " + r.detail;
  Execute(r.path, 1.0);
  return "";
}

PickAttempt HarvestLoop::Pick(const TrackedFruit& target, int attempt) {
  PickAttempt out;
  out.track = target.id;
  out.attempt = attempt;
  out.estimate = target.best;
  const GraspEstimate& e = target.best;
  const Eigen::Vector3d c = X_BW_ * e.centre_W;
  Eigen::Vector3d a = X_BW_.linear() * e.approach_W;
  if (attempt > 1) {
    // A retry comes from the arm's side: the approach turned towards the line from the
    // shoulder to the fruit, by at most kApproachCone, which keeps the wrist out of the canopy.
    const Eigen::Vector3d from_arm = (c - shoulder_B_).normalized();
    const double angle = std::acos(std::clamp(a.dot(from_arm), -1.0, 1.0));
    if (angle > 1e-6) {
      const Eigen::Vector3d axis = a.cross(from_arm).normalized();
      a = Eigen::AngleAxisd(std::min(angle, kApproachCone), axis) * a;
    }
  }
  // The estimated approach if its pre-grasp pose has a collision-free IK solution from which the
  // straight approach is free, else the nearest such direction within kApproachCone of it.
  const double margin = VoxelMargin(s_.map.resolution, s_.planner.padding_m);
  PickPoses poses = PickPosesFor(c, a, e.radius, margin);
  world_.SetObstaclePoints(ObstaclesInBase(), s_.map.resolution, poses.allowed, FruitInBase(target.id));
  const Vector6d q0 = robot_.JointPositions();
  std::vector<Vector6d> pre_goal;
  const std::vector<Eigen::Vector3d> directions = ApproachCandidates(a);
  for (size_t k = 0; k < directions.size() && pre_goal.empty(); k += k == 0 ? 1 : kCandidateStride) {
    const PickPoses p = PickPosesFor(c, directions[k], e.radius, margin);
    for (const Vector6d& q : ik_.Solve(p.pre_grasp, q0)) {
      if (!world_.IsValid(q) || !planner_.CartesianSegment(q, p.grasp).ok()) continue;
      poses = p;
      pre_goal = {q};
      break;
    }
  }
  const Eigen::Isometry3d& grasp = poses.grasp;
  const Eigen::Isometry3d& pre = poses.pre_grasp;

  // Near the approach line (after a local view along it): straight in; else (or when the
  // straight approach from there is blocked) plan to the checked pre-grasp configuration, else
  // to any collision-free IK solution of the pre-grasp pose.
  PlanResult transit, approach;
  auto approach_from = [&](const PlanResult& t) {
    if (t.ok()) approach = planner_.CartesianSegment(t.path.back(), grasp);
    return t.ok() && approach.ok();
  };
  bool ready = false;
  if ((ik_.Forward(q0).translation() - pre.translation()).norm() < 0.4) {
    ready = approach_from(transit = planner_.CartesianSegment(q0, pre));
  }
  if (!ready && !pre_goal.empty()) ready = approach_from(transit = planner_.PlanToConfigurations(q0, pre_goal, options_));
  if (!ready && !transit.ok()) ready = approach_from(transit = planner_.PlanToPose(q0, pre, options_));
  if (!transit.ok()) {
    out.status = transit.status == PlanStatus::kNoIk || transit.status == PlanStatus::kGoalInCollision
                     ? "no_ik"
                     : "no_path";
    out.detail = std::string(ToString(transit.status)) + ": " + transit.detail;
    return out;
  }
  if (!ready) {
    out.status = "no_path";
    out.detail = std::string("approach ") + ToString(approach.status) + ": " + approach.detail;
    return out;
  }
  out.path = transit.path;
  if (cb_.pick_start) cb_.pick_start(out);
  robot_.SetGripper(false, 0.0);
  Execute(transit.path, 1.0);
  Execute(approach.path, kApproachSpeed);
  if (cb_.grasping) cb_.grasping();
  robot_.SetGripper(true, 0.5);
  // Pull back along the approach line, the wrist turning by kTwistAngle on the way.
  std::vector<Vector6d> back(approach.path.rbegin(), approach.path.rend());
  const double twist = back.front()[5] > 0.0 ? -kTwistAngle : kTwistAngle;  // towards mid-range
  for (size_t k = 0; k < back.size(); ++k) back[k][5] += twist * k / std::max<size_t>(1, back.size() - 1);
  back.front() = robot_.JointPositions();
  Execute(back, kPullSpeed);

  if (!robot_.grasp_state().holding) {
    robot_.SetGripper(false, 0.3);
    out.status = "not_held";
    return out;
  }
  // To the bin with the fruit as part of the robot.
  picked_.insert(target.id);
  world_.AttachSphere(e.radius, Eigen::Vector3d(0, 0, kPalmToFruit + e.radius));
  // Over the bin, pointing down, at one of nine spots in turn (a 3 x 3 grid: dropped in one
  // place the fruit stack up over the rim), else the next one the arm can reach.
  const Eigen::AlignedBox3d& bin = setup_.base.bin_inside;
  std::string to_bin;
  for (size_t k = 0; k < 9; ++k) {
    const size_t spot = (picked_.size() + 4 * k) % 9;  // 4 is coprime to 9: every spot once
    const Eigen::Vector3d over(bin.center().x() + 0.3 * (static_cast<double>(spot % 3) - 1.0) * bin.sizes().x(),
                               bin.center().y() + 0.3 * (static_cast<double>(spot / 3) - 1.0) * bin.sizes().y(),
                               bin.max().z() + kReleaseHeight);
    to_bin = MoveToPose(GraspToolPose(over, -Eigen::Vector3d::UnitZ()), poses.allowed);
    if (to_bin.empty()) break;
  }
  if (!to_bin.empty()) out.detail = "no path to the bin (" + to_bin + "); released where it was";
  world_.AttachSphere(0.0, Eigen::Vector3d::Zero());
  robot_.SetGripper(false, 0.3);
  // A fruit wedged between the open fingers is shaken loose: the last wrist joint turns to and
  // fro (fruit stuck in the open gripper were carried into the next pick).
  for (int shake = 0; shake < 3 && robot_.grasp_state().fingers_in_contact > 0; ++shake) {
    const Vector6d q = robot_.JointPositions();
    Vector6d turned = q;
    turned[5] += kShakeAngle;
    Execute({q, turned, q}, 1.0);
  }
  out.status = "picked";
  return out;
}

void HarvestLoop::Run(const Callbacks& cb) {
  cb_ = cb;
  const std::string& kind = s_.strategy.kind;
  if (kind == "local") {
    // A 4 x 3 grid of views facing the row, 5 cm in front of the arm (3 x 3 at 0.2 m: 24
    // fruit detected in 3 episodes, this: 33); a view the arm cannot take there (the middle row
    // folds the wrist onto the upper arm, the bottom one meets the platform) is taken 0.15 m,
    // else 0.3 m in front of it (10 episodes, oracle: 146 fruit detected against 122, 106
    // harvested against 76; at 0.3 m alone the camera came within its minimum range of the
    // wood nearest the robot, which stayed out of the map: 91 harvested, 38 collisions).
    for (double z : {-0.4, 0.05, 0.5}) {
      for (double x : {-0.45, -0.15, 0.15, 0.45}) {
        for (double y : {0.05, 0.15, 0.3}) {
          if (MoveToPose(GraspToolPose(Eigen::Vector3d(x, y, z), Eigen::Vector3d::UnitY())).empty()) {
            Observe(robot_.Capture("wrist"), robot_.JointPositions());
            break;
          }
        }
      }
    }
  } else {
    MoveTo(ScanConfiguration());
    Observe(robot_.Capture("base"), robot_.JointPositions());
  }

  std::map<int, int> tries;
  for (std::vector<const TrackedFruit*> open = tracker_.open(); !open.empty(); open = tracker_.open()) {
    if (cb_.clock && cb_.clock() > s_.strategy.episode_time_limit_s) {
      for (const TrackedFruit* t : open) timed_out_.push_back(t->best);
      break;
    }
    auto key = [&](const TrackedFruit* t) {
      const Eigen::Vector3d d = t->best.centre_W - shoulder_W_;
      return std::hypot(d.x(), d.y()) + 0.3 * d.z();
    };
    const TrackedFruit* next = *std::min_element(
        open.begin(), open.end(), [&](const TrackedFruit* a, const TrackedFruit* b) { return key(a) < key(b); });
    int id = next->id;
    if (kind == "global_to_local" && tries[id] == 0) {
      // A close look along the estimated approach; the view's estimate replaces the global one
      // when it is the same fruit. A fruit the close view does not see again is gone (knocked
      // off) or was never one: it is closed as lost.
      const GraspEstimate g = next->best;
      const int seen_before = next->observations;
      const Eigen::Vector3d a = X_BW_.linear() * g.approach_W;
      const Eigen::Vector3d view = X_BW_ * g.centre_W - a * s_.strategy.view_distance_m;
      if (MoveToPose(GraspToolPose(view, a)).empty()) {
        Observe(robot_.Capture("wrist"), robot_.JointPositions());
        if (tracker_.Find(id)->observations == seen_before) {
          PickAttempt lost;
          lost.track = id;
          lost.estimate = g;
          lost.status = "lost";
          lost.detail = "the close view did not see it again";
          attempts_.push_back(lost);
          if (cb_.pick_end) cb_.pick_end(lost);
          tracker_.Close(id);
          continue;
        }
      }
    }
    const TrackedFruit target = *tracker_.Find(id);
    PickAttempt attempt = Pick(target, ++tries[id]);
    attempts_.push_back(attempt);
    if (cb_.pick_end) cb_.pick_end(attempt);
    const bool planning_failed = attempt.status == "no_ik" || attempt.status == "no_path";
    if (!planning_failed || tries[id] >= s_.strategy.max_attempts) {
      tracker_.Close(id);
      if (!planning_failed) map_.ClearSphere(target.best.centre_W, target.best.radius + 0.02);
    }
  }
}

}  // namespace pomona
