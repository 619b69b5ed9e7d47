#include "harvest/harvest_loop.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <stdexcept>

#include "common/grasp_geometry.h"
#include "common/profile.h"
#include "perception/point_cloud.h"
#include "planning/pick_geometry.h"
#include "planning/trajectory_timing.h"

namespace pomona {
namespace {

constexpr double kNeighbourhood = 0.3;   // m, obstacle points handed to the grasp estimator
constexpr double kMapMargin = 0.35;      // m beyond the reach that the map keeps
constexpr double kApproachSpeed = 1.0;   // fraction of the joint limits on the final approach
constexpr double kOnFruit = 0.01;        // m from a fitted fruit surface: obstacle points there are fruit
// The robot's own pixels: those whose point lies within kSelfMargin (m) of the robot as a camera
// sees it (CollisionWorld::OnSeenRobot; its visual shapes, since the joint housings stand out of
// the collision cylinders), and those within kSelfRing px of one, where the depth camera gives a
// silhouette's edge depths between the arm and what lies behind it. Either left in the map
// becomes phantom obstacles round the arm.
constexpr double kSelfMargin = 0.03;
constexpr int kSelfRing = 2;
constexpr double kClusterRadius = 0.15;  // m, fruit this close to the target are its cluster
// m from the target within which a pick ignores thin wood (WorkspaceMap::Thin): the twigs a fruit
// hangs among, which the fingers brush aside; it reaches just past the pre-grasp pose's flange,
// 0.23 m from the fruit's centre.
constexpr double kSpareThin = 0.25;
// m, the flange over the bin's rim at release: the fingertips stay clear of a pile in it (lower,
// they strike the pile and fling fruit out).
constexpr double kReleaseHeight = 0.22;
constexpr size_t kCandidateStride = 8;      // every 8th of ApproachCandidates' 240 (30 tried)
constexpr double kShakeAngle = 1.0;         // rad the wrist turns to shake a stuck fruit loose
constexpr double kSeenCloseAngle = 30.0 * M_PI / 180.0;  // a wrist view this near the approach will do
constexpr double kSeenCloseDistance = 0.2;  // m beyond view_distance_m that such a view may be
constexpr double kUpperRow = 0.5;           // m above the arm base: the sweeps' top row of wrist views
constexpr double kMiddleRow = 0.05;         // and their middle and bottom rows
constexpr double kBottomRow = -0.4;
constexpr double kLookDown = 60.0 * M_PI / 180.0;  // below the horizontal: the local sweep's first row
constexpr double kRunOnAngle = 10.0 * M_PI / 180.0;  // a straight transit this near the approach runs on
constexpr double kTouchCone = 20.0 * M_PI / 180.0;  // no new approach this near one the guard stopped
constexpr size_t kMaxTouches = 2;                   // approaches tried after the first one stopped

// The way back from q along `path`: q, then the path's waypoints from the one nearest q to its
// first.
std::vector<Vector6d> BackAlong(const std::vector<Vector6d>& path, const Vector6d& q) {
  size_t k = 0;
  for (size_t j = 1; j < path.size(); ++j) {
    if ((path[j] - q).norm() < (path[k] - q).norm()) k = j;
  }
  std::vector<Vector6d> back{q};
  for (size_t j = k + 1; j-- > 0;) back.push_back(path[j]);
  return back;
}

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
      map_(s.map.resolution, s.map.max_range_m, s.map.min_points, s.map.line_points),
      vmax_(6),
      amax_(6) {
  world_.AddRobotSurroundings(setup_.base, setup_.X_WB.translation().z());
  // Known lines within the map's reach, as points close enough that their voxels join up.
  const double step = 0.5 * s.map.resolution;
  for (const HarvestSetup::Line& l : setup_.known_lines) {
    const Eigen::Vector3d a = X_BW_ * l.a_W, b = X_BW_ * l.b_W;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / n);
      if ((p - shoulder_B_).norm() <= s.robot.reach_m + kMapMargin) known_B_.push_back(p);
    }
  }
  const KinematicChain arm = model.Chain(model.root(), "tool0");
  for (int k = 0; k < 6; ++k) {
    vmax_[k] = arm.joints[arm.moving[k]]->velocity;
    amax_[k] = M_PI;  // UR5: 180 deg/s^2 (FACTS: UR5)
  }
}

bool HarvestLoop::InReach(const Eigen::Vector3d& p_W) const {
  return (p_W - shoulder_W_).norm() <= s_.robot.reach_m;
}

std::vector<Eigen::Vector3d> HarvestLoop::ObstaclesInBase(const Eigen::Vector3d& spare, double spare_radius) const {
  std::vector<Eigen::Vector3d> out = map_.OccupiedCentres(spare, spare_radius);
  for (Eigen::Vector3d& p : out) p = X_BW_ * p;
  out.insert(out.end(), known_B_.begin(), known_B_.end());
  // Where the robot is now is free, whatever noise or a swinging branch left in the map.
  return world_.RemoveRobotPoints(robot_.JointPositions(), out, VoxelMargin(s_.map.resolution, s_.planner.padding_m));
}

std::vector<int> HarvestLoop::WithoutRobot(const RgbdFrame& frame, const Vector6d& q, const std::vector<int>& pixels) const {
  const int w = frame.depth.width, h = frame.depth.height;
  std::vector<int> with_depth;
  for (int i : pixels) {
    if (frame.depth.data[i] > 0.0f) with_depth.push_back(i);
  }
  Points p_B = BackProject(frame, with_depth);  // one point per pixel, in its order
  for (Eigen::Vector3d& p : p_B) p = X_BW_ * p;
  const std::vector<bool> robot = world_.OnSeenRobot(q, p_B, kSelfMargin);
  std::vector<bool> own(frame.depth.data.size(), false);
  for (size_t k = 0; k < with_depth.size(); ++k) {
    if (!robot[k]) continue;
    const int x = with_depth[k] % w, y = with_depth[k] / w;
    for (int v = std::max(0, y - kSelfRing); v <= std::min(h - 1, y + kSelfRing); ++v) {
      for (int u = std::max(0, x - kSelfRing); u <= std::min(w - 1, x + kSelfRing); ++u) own[v * w + u] = true;
    }
  }
  std::vector<int> out;
  for (int i : with_depth) {
    if (!own[i]) out.push_back(i);
  }
  return out;
}

void HarvestLoop::Observe(const RgbdFrame& frame, const Vector6d& q) {
  if (cb_.frame) cb_.frame(frame);
  std::optional<ScopedStage> stage(Stage::kPerception);
  const std::vector<Detection> fruit = detector_.Detect(frame);
  // Obstacles: 1 cm points within the map's reach, of the pixels that are not the robot's own.
  const std::vector<int> obstacles = detector_.ObstaclePixels(frame, fruit, s_.map.ignore_foliage);
  const std::vector<int> pixels = WithoutRobot(frame, q, obstacles);
  auto points_of = [&](const std::vector<int>& px) {
    return Neighbourhood(VoxelDownsample(BackProject(frame, px), 0.01), shoulder_W_, s_.robot.reach_m + kMapMargin);
  };
  stage.emplace(Stage::kMap);
  map_.Insert(points_of(pixels), frame.X_WC.translation());
  // For an estimator that reads them: the foliage the map leaves out (not the robot's).
  Points foliage;
  if (estimator_.UsesFoliage() && s_.map.ignore_foliage) {
    const std::vector<int> all = WithoutRobot(frame, q, detector_.ObstaclePixels(frame, fruit, false));
    std::vector<int> leaves;  // both lists are in pixel order
    std::set_difference(all.begin(), all.end(), obstacles.begin(), obstacles.end(), std::back_inserter(leaves));
    foliage = VoxelDownsample(BackProject(frame, leaves), kFoliageVoxel);
  }

  // The estimator's obstacle points: of the pixels whose depth their obstacle neighbours share
  // (not the flying pixels between an edge and what lies behind it), those in occupied leaves (stray
  // pixels, and what another view saw through, left out) and, once each detection has its
  // sphere, not on any of the frame's fruit (their shaded rims fall outside the colour masks).
  // The map keeps every point: thin wood is mostly edge.
  Points mapped = map_.InOccupied(points_of(DepthConsistent(frame, pixels)));
  stage.emplace(Stage::kPerception);
  std::vector<GraspInput> inputs;
  std::vector<Eigen::Vector3d> means;  // of each input's fruit points
  for (const Detection& d : fruit) {
    GraspInput in;
    in.frame = &frame;
    in.detection = &d;
    in.fruit_W = BackProject(frame, d.pixels);
    if (in.fruit_W.size() < 8) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : in.fruit_W) mean += p;
    means.push_back(mean / static_cast<double>(in.fruit_W.size()));
    inputs.push_back(std::move(in));
  }
  for (size_t k = 0; k < inputs.size(); ++k) inputs[k].foliage_W = Neighbourhood(foliage, means[k], kNeighbourhood);
  // The obstacles change between the two passes (below); the foliage does not.
  auto estimate_all = [&] {
    for (size_t k = 0; k < inputs.size(); ++k) inputs[k].obstacles_W = Neighbourhood(mapped, means[k], kNeighbourhood);
    return estimator_.EstimateAll(inputs);
  };
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radii;
  for (const GraspEstimate& e : estimate_all()) {
    if (e.ok) centres.push_back(e.centre_W), radii.push_back(e.radius);
  }
  mapped = OutsideSpheres(mapped, centres, radii, kOnFruit);
  const std::vector<GraspEstimate> estimates = estimate_all();
  for (size_t k = 0; k < inputs.size(); ++k) {
    GraspEstimate e = estimates[k];
    if (!e.ok || !InReach(e.centre_W)) continue;
    e.score = inputs[k].detection->score;
    const int id = tracker_.Update(e);
    seen_[id] = tracker_.Find(id)->best;
  }
}

bool HarvestLoop::Execute(const std::vector<Vector6d>& path, double speed, double guard_force_n) {
  std::vector<Eigen::VectorXd> waypoints(path.begin(), path.end());
  TimingOptions timing;
  timing.dt = 1.0 / s_.physics.rate_hz;
  const JointTrajectory t = TimeOptimalTrajectory(waypoints, speed * vmax_, speed * amax_, timing);
  phase_s_[phase_] += t.duration();
  if (guard_force_n <= 0.0) {
    robot_.Execute(t);
    return true;
  }
  const double t0 = cb_.clock ? cb_.clock() : 0.0;
  const bool reached = robot_.ExecuteGuarded(t, guard_force_n);
  if (!reached && cb_.clock) phase_s_[phase_] += cb_.clock() - t0 - t.duration();  // the part it ran
  return reached;
}

void HarvestLoop::Grip(GripperCommand command, double settle_s, const char* phase) {
  if (settle_s > 0.0) phase_s_[phase] += settle_s;
  robot_.SetGripper(command, settle_s);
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
  const std::vector<Vector6d> goals = ik_.Solve(X_BT, robot_.JointPositions());
  if (goals.empty()) return "no_ik: no IK solution for the pose";
  return MoveToNearest(goals, allowed);
}

std::string HarvestLoop::MoveToNearest(const std::vector<Vector6d>& goals, const std::vector<AllowedRegion>& allowed) {
  world_.SetObstaclePoints(ObstaclesInBase(), s_.map.resolution, allowed, FruitInBase());
  const PlanResult r = PlanToNearest(robot_.JointPositions(), goals);
  if (!r.ok()) return std::string(ToString(r.status)) + ": " + r.detail;
  Execute(r.path, 1.0);
  return "";
}

PlanResult HarvestLoop::PlanToNearest(const Vector6d& q0, const std::vector<Vector6d>& goals) const {
  // Each goal as the planner will reach it (the nearest 2 pi-equivalent of each joint), then
  // checked: one outside the joint limits until turned a full turn back is not dropped.
  std::vector<Vector6d> free;
  for (const Vector6d& goal : goals) {
    const Vector6d g = planner_.NearestEquivalent(q0, goal);
    if (world_.IsValid(g)) free.push_back(g);
  }
  if (free.empty()) {
    PlanResult r;
    r.status = PlanStatus::kGoalInCollision;
    r.detail = "every goal configuration collides";
    return r;
  }
  // The nearest first (in time: the largest joint move; a path to a far one, e.g. with the wrist
  // flipped, is long), then all of them.
  std::stable_sort(free.begin(), free.end(), [&](const Vector6d& a, const Vector6d& b) {
    return (a - q0).cwiseAbs().maxCoeff() < (b - q0).cwiseAbs().maxCoeff();
  });
  PlanResult r = planner_.PlanToConfigurations(q0, {free.front()}, options_);
  plan_wall_s_ += r.planning_time_s;
  if (!r.ok() && free.size() > 1) {
    r = planner_.PlanToConfigurations(q0, free, options_);
    plan_wall_s_ += r.planning_time_s;
  }
  return r;
}

std::vector<Vector6d> HarvestLoop::ReleaseConfigurations(const Eigen::Vector3d& spot, double held,
                                                          const Vector6d& q0) const {
  // Pointing down, or tilted by 30 or 50 deg towards any of eight sides: an open gripper drops
  // the fruit either way, and a tilted one saves the wrist a long turn. The roll about the tool
  // axis (the last joint) is kept where it is.
  std::vector<Vector6d> out;
  for (double tilt : {0.0, 30.0, 50.0}) {
    for (int side = 0; side < (tilt > 0.0 ? 8 : 1); ++side) {
      const Eigen::Vector3d axis(std::cos(side * M_PI / 4.0), std::sin(side * M_PI / 4.0), 0.0);
      const Eigen::Vector3d z = Eigen::AngleAxisd(tilt * M_PI / 180.0, axis) * -Eigen::Vector3d::UnitZ();
      for (Vector6d q : ik_.Solve(GraspToolPose(spot - z * held, z), q0)) {
        q[5] = q0[5];
        out.push_back(q);
      }
    }
  }
  return out;
}

// What the steps of one pick share: the target in B, the obstacles it is planned against, the
// approach directions it may take and the guard's record.
struct HarvestLoop::PickContext {
  const GraspEstimate& e;
  Eigen::Vector3d p_BF;                    // the fruit's centre, B
  Eigen::Vector3d a_B;                     // the approach aimed at (unit, gripper to fruit), B
  double margin;                           // VoxelMargin of the map and padding
  std::vector<Eigen::Vector3d> obstacles;  // the map's, thin wood near the target spared, B
  std::vector<Eigen::Vector3d> fruit;      // the other fruit seen, B
  std::vector<Eigen::Vector3d> directions; // ApproachCandidates(a)
  std::vector<Eigen::Vector3d> round_fruit;  // obstacles and fruit where the open fingers go
  std::vector<Eigen::Vector3d> touched;    // approaches the guard stopped
  PickPoses poses;                         // the chosen approach's
  PlanResult approach;                     // its straight segment, pre-grasp to grasp
};

PickPoses HarvestLoop::PosesAlong(const PickContext& p, const Eigen::Vector3d& d, double shell) const {
  return PickPosesFor(p.p_BF, d, p.e.radius, p.margin, shell,
                      FingerRoll(p.p_BF, d, p.e.radius, p.round_fruit, 0.5 * s_.map.resolution));
}

std::vector<Vector6d> HarvestLoop::ChooseApproach(PickContext& p, const Vector6d& q0) {
  // The estimated approach if its pre-grasp pose has a collision-free IK solution from which the
  // straight approach is free, else the nearest such direction within kApproachCone of it:
  // first with no wood allowed in the shell where the pads close (the fingertips struck wood
  // there), then with it allowed. None within kTouchCone of an approach the guard stopped.
  auto untouched = [&](const Eigen::Vector3d& d) {
    return std::none_of(p.touched.begin(), p.touched.end(),
                        [&](const Eigen::Vector3d& t) { return d.dot(t) > std::cos(kTouchCone); });
  };
  for (double shell : {0.0, kPadShell}) {
    p.poses = PosesAlong(p, p.a_B, shell);
    world_.SetObstaclePoints(p.obstacles, s_.map.resolution, p.poses.allowed, p.fruit);
    for (size_t k = 0; k < p.directions.size(); k += k == 0 ? 1 : kCandidateStride) {
      if (!untouched(p.directions[k])) continue;
      const PickPoses poses = PosesAlong(p, p.directions[k], shell);
      for (const Vector6d& q : ik_.Solve(poses.pre_grasp, q0)) {
        if (!world_.IsValid(q) || !planner_.CartesianSegment(q, poses.grasp).ok()) continue;
        p.poses = poses;
        return {q};
      }
    }
  }
  return {};
}

HarvestLoop::Reach HarvestLoop::TransitAndApproach(PickContext& p, const std::vector<Vector6d>& pre_goal,
                                                   PickAttempt& out) {
  const Vector6d q0 = robot_.JointPositions();
  const Eigen::Isometry3d& grasp = p.poses.grasp;
  const Eigen::Isometry3d& pre = p.poses.pre_grasp;
  // Near the approach line (after a local view along it, or a stopped approach): straight
  // in; else (or when the straight approach from there is blocked) plan to the checked
  // pre-grasp configuration, else to any collision-free IK solution of the pre-grasp pose.
  PlanResult transit;
  auto approach_from = [&](const PlanResult& t) {
    if (t.ok()) p.approach = planner_.CartesianSegment(t.path.back(), grasp);
    return t.ok() && p.approach.ok();
  };
  bool ready = false;
  if ((ik_.Forward(q0).translation() - pre.translation()).norm() < 0.4) {
    ready = approach_from(transit = planner_.CartesianSegment(q0, pre));
  }
  const bool straight = ready;
  if (!ready && !pre_goal.empty()) {
    ready = approach_from(transit = planner_.PlanToConfigurations(q0, pre_goal, options_));
    plan_wall_s_ += transit.planning_time_s;
  }
  if (!ready && !transit.ok()) {
    ready = approach_from(transit = planner_.PlanToPose(q0, pre, options_));
    plan_wall_s_ += transit.planning_time_s;
  }
  if (!transit.ok()) {
    out.status = transit.status == PlanStatus::kNoIk || transit.status == PlanStatus::kGoalInCollision
                     ? PickStatus::kNoIk
                     : PickStatus::kNoPath;
    out.detail = std::string(ToString(transit.status)) + ": " + transit.detail;
    return Reach::kFailed;
  }
  if (!ready) {
    out.status = PickStatus::kNoPath;
    out.detail = std::string("approach ") + ToString(p.approach.status) + ": " + p.approach.detail;
    return Reach::kFailed;
  }
  if (p.touched.empty()) {
    out.path = transit.path;
    if (cb_.pick_start) cb_.pick_start(out);
    Grip(GripperCommand::kOpen, 0.0, "");
  }
  // A straight transit that runs on into the approach (from a close view along it) is one
  // motion; else the arm stops at the pre-grasp pose, which a blended corner would cut.
  const Eigen::Vector3d in = pre.translation() - ik_.Forward(transit.path.front()).translation();
  const Eigen::Vector3d ahead = grasp.translation() - pre.translation();
  phase_ = "transit";
  std::vector<Vector6d> guarded = p.approach.path;
  double speed = kApproachSpeed;
  if (straight && in.norm() > 1e-3 && in.normalized().dot(ahead.normalized()) > std::cos(kRunOnAngle)) {
    guarded = transit.path;
    guarded.insert(guarded.end(), p.approach.path.begin() + 1, p.approach.path.end());
    speed = std::min(1.0, kApproachSpeed);
  } else {
    Execute(transit.path, 1.0);
    phase_ = "approach";
  }
  if (Execute(guarded, speed, s_.strategy.guard_force_n)) return Reach::kAtFruit;
  // A protective stop: back out along the motion to its start.
  p.touched.push_back(grasp.linear().col(2));
  phase_ = "back_out";
  Execute(BackAlong(guarded, robot_.JointPositions()), 1.0);
  return Reach::kStopped;
}

bool HarvestLoop::PullAndCarry(const PickContext& p, const TrackedFruit& target, std::string& carry_failure) {
  // Pull back along the approach line, the wrist turning by pull_twist_deg on the way, and on to
  // the bin without stopping (the move planned from the pull's end with the fruit as part of the
  // robot; a fruit not held at the bin was not picked).
  std::vector<Vector6d> motion(p.approach.path.rbegin(), p.approach.path.rend());
  const double turn = s_.strategy.pull_twist_deg * M_PI / 180.0;
  const double twist = motion.front()[5] > 0.0 ? -turn : turn;  // towards mid-range
  for (size_t k = 0; k < motion.size(); ++k) motion[k][5] += twist * k / std::max<size_t>(1, motion.size() - 1);
  motion.front() = robot_.JointPositions();
  picked_.insert(target.id);
  const double held = kPalmToFruit + p.e.radius;  // flange to the held fruit's centre
  world_.AttachSphere(p.e.radius, Eigen::Vector3d(0, 0, held));
  // Over the bin at one of nine spots in turn (a 3 x 3 grid: dropped in one place the fruit
  // stack up over the rim), else the next one the arm can reach.
  const Eigen::AlignedBox3d& bin = setup_.base.bin_inside;
  const Vector6d pulled = motion.back();
  world_.SetObstaclePoints(ObstaclesInBase(p.e.centre_W, kSpareThin), s_.map.resolution, p.poses.allowed, FruitInBase());
  carry_failure.clear();
  for (size_t k = 0; k < 9; ++k) {
    const size_t spot = (picked_.size() + 4 * k) % 9;  // 4 is coprime to 9: every spot once
    const Eigen::Vector3d over(bin.center().x() + 0.3 * (static_cast<double>(spot % 3) - 1.0) * bin.sizes().x(),
                               bin.center().y() + 0.3 * (static_cast<double>(spot / 3) - 1.0) * bin.sizes().y(),
                               bin.max().z() + kReleaseHeight - held);
    const PlanResult carry = PlanToNearest(pulled, ReleaseConfigurations(over, held, pulled));
    if (carry.ok()) {
      motion.insert(motion.end(), carry.path.begin() + 1, carry.path.end());
      carry_failure.clear();
      break;
    }
    carry_failure = std::string(ToString(carry.status)) + ": " + carry.detail;
  }
  phase_ = "pull_carry";
  Execute(motion, 1.0);
  world_.AttachSphere(0.0, Eigen::Vector3d::Zero());
  if (robot_.grasp_state().holding) return true;
  picked_.erase(target.id);
  return false;
}

void HarvestLoop::Release() {
  Grip(GripperCommand::kRelease, 0.3, "release");
  phase_ = "shake";
  // A fruit wedged between the open fingers is shaken loose: the last wrist joint turns to and
  // fro (fruit stuck in the open gripper were carried into the next pick).
  for (int shake = 0; shake < 3 && robot_.grasp_state().fingers_in_contact > 0; ++shake) {
    const Vector6d q = robot_.JointPositions();
    Vector6d turned = q;
    turned[5] += kShakeAngle;
    Execute({q, turned, q}, 1.0);
  }
}

PickAttempt HarvestLoop::Pick(const TrackedFruit& target, int attempt) {
  PickAttempt out;
  out.track = target.id;
  out.attempt = attempt;
  out.estimate = target.best;
  const GraspEstimate& e = target.best;
  PickContext p{e, X_BW_ * e.centre_W, X_BW_.linear() * e.approach_W, VoxelMargin(s_.map.resolution, s_.planner.padding_m)};
  if (attempt > 1) {
    // A retry comes from the arm's side: the approach turned towards the line from the
    // shoulder to the fruit, by at most kApproachCone, which keeps the wrist out of the canopy.
    const Eigen::Vector3d from_arm = (p.p_BF - shoulder_B_).normalized();
    const double angle = std::acos(std::clamp(p.a_B.dot(from_arm), -1.0, 1.0));
    if (angle > 1e-6) {
      const Eigen::Vector3d axis = p.a_B.cross(from_arm).normalized();
      p.a_B = Eigen::AngleAxisd(std::min(angle, kApproachCone), axis) * p.a_B;
    }
  }
  p.obstacles = ObstaclesInBase(e.centre_W, kSpareThin);
  p.fruit = FruitInBase(target.id);
  p.directions = ApproachCandidates(p.a_B);
  // The map's leaves (and neighbours) round the fruit, where the open fingers go: each
  // direction's grasp turns its fingers past the most of them (FingerRoll).
  for (const std::vector<Eigen::Vector3d>* set : {&p.obstacles, &p.fruit}) {
    for (const Eigen::Vector3d& q : *set) {
      if ((q - p.p_BF).norm() < e.radius + kFingerReach + s_.map.resolution) p.round_fruit.push_back(q);
    }
  }
  // Choose the approach, transit and approach; after a protective stop, another approach.
  for (;;) {
    const std::vector<Vector6d> pre_goal = ChooseApproach(p, robot_.JointPositions());
    if (pre_goal.empty() && !p.touched.empty()) {
      out.status = PickStatus::kNoPath;
      out.detail = "the approach touched wood (a protective stop) and no other was free";
      return out;
    }
    const Reach reach = TransitAndApproach(p, pre_goal, out);
    if (reach == Reach::kFailed) return out;
    if (reach == Reach::kAtFruit) break;
    if (p.touched.size() > kMaxTouches) {
      out.status = PickStatus::kNoPath;
      out.detail = "the approach touched wood (a protective stop) on each of " + std::to_string(p.touched.size()) + " tries";
      return out;
    }
  }
  if (cb_.grasping) cb_.grasping();
  Grip(GripperCommand::kClose, s_.strategy.grasp_close_s, "close");
  if (cb_.closed) cb_.closed();
  // Pull and carry; release (and shake loose) over the bin, or where the fruit was lost.
  std::string carry_failure;  // why no path to the bin was found, if none was
  if (!PullAndCarry(p, target, carry_failure)) {
    Grip(GripperCommand::kRelease, 0.3, "release");
    Grip(GripperCommand::kOpen, 0.0, "");
    out.status = PickStatus::kNotHeld;
    return out;
  }
  if (!carry_failure.empty()) out.detail = "no path to the bin (" + carry_failure + "); released where it was";
  Release();
  Grip(GripperCommand::kOpen, 0.0, "");  // back to the width the planner checks
  out.status = PickStatus::kPicked;
  return out;
}

std::vector<const TrackedFruit*> HarvestLoop::OpenTargets() const {
  std::vector<const TrackedFruit*> open = tracker_.open();
  if (cb_.pick_only) {
    open.erase(std::remove_if(open.begin(), open.end(), [&](const TrackedFruit* t) { return !cb_.pick_only(t->best); }),
               open.end());
  }
  return open;
}

void HarvestLoop::Sweep(double z, bool from_scan_side, double look_down) {
  const Eigen::Vector3d look(0.0, std::cos(look_down), -std::sin(look_down));
  std::vector<double> xs = {-0.45, -0.15, 0.15, 0.45};  // the sweep's columns, m along the row
  if (from_scan_side) std::reverse(xs.begin(), xs.end());
  for (double x : xs) {
    for (double y : {0.05, 0.15, 0.3}) {
      if (MoveToPose(GraspToolPose(Eigen::Vector3d(x, y, z), look)).empty()) {
        Observe(robot_.Capture("wrist"), robot_.JointPositions());
        break;
      }
    }
  }
}

void HarvestLoop::Run(const Callbacks& cb) {
  cb_ = cb;
  const StrategyKind kind = s_.strategy.kind;
  if (kind == StrategyKind::kLocal) {
    // First the top row looking down by kLookDown on the space between the arm and the row
    // that the forearm swings through: the facing views below see it only from within the
    // camera's minimum range or not at all, and the arm struck wood and knocked off fruit there.
    // Then, top down so that each move is planned against what the views above it mapped, a
    // 4 x 3 grid of views facing the row, 5 cm in front of the arm, close enough to see between
    // the leaves; a view the arm cannot take there (the middle row folds the wrist onto the upper
    // arm, the bottom one meets the platform) is taken 0.15 m, else 0.3 m in front of it.
    // Farther out throughout, the camera comes within its minimum range of the wood nearest the
    // robot, which then stays out of the map.
    Sweep(kUpperRow, false, kLookDown);
    Sweep(kUpperRow, true);
    Sweep(kMiddleRow, false);
    Sweep(kBottomRow, true);
  } else {
    MoveToNearest({ScanConfiguration()});
    Observe(robot_.Capture("base"), robot_.JointPositions());
    // The base camera sees the canopy up to about 1.8 m; the arm reaches 0.5 m higher, where
    // thin wood no camera had seen strikes its links on the way to and from high fruit. Four
    // wrist views along the local sweep's top row map it first, from the scan pose's side.
    if (kind == StrategyKind::kGlobalToLocal) Sweep(kUpperRow, true);
  }

  auto out_of_time = [&] { return cb_.clock && cb_.clock() > s_.strategy.episode_time_limit_s; };
  std::map<int, int> tries;
  int rescans = kind == StrategyKind::kGlobalToLocal ? s_.strategy.rescans : 0;
  for (std::vector<const TrackedFruit*> open = OpenTargets();; open = OpenTargets()) {
    if (open.empty()) {
      // Every target done: look again for fruit no view found, the base camera (the picks have
      // taken away fruit that hid others) and the wrist camera along the local sweep's middle
      // and bottom rows, below the upper-canopy views.
      if (rescans-- <= 0 || out_of_time()) break;
      if (cb_.rescan) cb_.rescan();
      phase_ = "view";
      MoveToNearest({ScanConfiguration()});
      Observe(robot_.Capture("base"), robot_.JointPositions());
      Sweep(kMiddleRow, true);
      Sweep(kBottomRow, false);
      if (OpenTargets().empty()) break;
      continue;
    }
    if (out_of_time()) {
      for (const TrackedFruit* t : open) timed_out_.push_back(t->best);
      break;
    }
    auto key = [&](const TrackedFruit* t) {
      const Eigen::Vector3d d = t->best.centre_W - shoulder_W_;
      return std::hypot(d.x(), d.y()) + 0.3 * d.z();
    };
    const auto nearest = std::min_element(
        open.begin(), open.end(), [&](const TrackedFruit* a, const TrackedFruit* b) { return key(a) < key(b); });
    PickChoice choice{(*nearest)->id, Eigen::Vector2d::Zero()};
    if (cb_.choose) {
      std::vector<PickCandidate> candidates;
      for (const TrackedFruit* t : open) candidates.push_back({t, tries[t->id]});
      std::sort(candidates.begin(), candidates.end(),
                [](const PickCandidate& a, const PickCandidate& b) { return a.fruit->id < b.fruit->id; });
      const auto suggested = std::find_if(candidates.begin(), candidates.end(),
                                          [&](const PickCandidate& c) { return c.fruit->id == choice.track; });
      choice = cb_.choose(candidates, static_cast<size_t>(suggested - candidates.begin()));
      if (std::none_of(open.begin(), open.end(), [&](const TrackedFruit* t) { return t->id == choice.track; })) {
        throw std::invalid_argument("pick choice: track " + std::to_string(choice.track) + " is not an open target");
      }
    }
    const int id = choice.track;
    const TrackedFruit* next = tracker_.Find(id);
    // A fruit already seen by the wrist camera from about where its own close view would be
    // (within kSeenCloseDistance of the view distance and 30 deg of its approach: a neighbour's
    // view) is not looked at again: another view from there adds time, not fruit.
    const GraspEstimate& b = next->best;
    const bool seen_close = b.camera == "wrist" && b.view_distance_m < s_.strategy.view_distance_m + kSeenCloseDistance &&
                            (b.centre_W - b.camera_W).normalized().dot(b.approach_W) > std::cos(kSeenCloseAngle);
    phase_s_.clear();
    plan_wall_s_ = 0.0;
    phase_ = "view";
    if (kind == StrategyKind::kGlobalToLocal && tries[id] == 0 && !seen_close) {
      // A close look along the estimated approach; the view's estimate replaces the global one
      // when it is the same fruit. A fruit the close view does not see again, with the depth at
      // its place beyond it, is gone (knocked off) or was never one: it is closed as lost. One
      // hidden there (a leaf in front) is picked from the estimate it had.
      const GraspEstimate g = next->best;
      const int seen_before = next->observations;
      const Eigen::Vector3d a = X_BW_.linear() * g.approach_W;
      const Eigen::Vector3d view = X_BW_ * g.centre_W - a * s_.strategy.view_distance_m;
      if (MoveToPose(GraspToolPose(view, a)).empty()) {
        const RgbdFrame close = robot_.Capture("wrist");
        Observe(close, robot_.JointPositions());
        if (tracker_.Find(id)->observations == seen_before && SeenThrough(close, g.centre_W, g.radius)) {
          PickAttempt lost;
          lost.track = id;
          lost.estimate = g;
          lost.status = PickStatus::kLost;
          lost.detail = "the close view did not see it again";
          lost.phase_s = phase_s_;
          lost.plan_wall_time_s = plan_wall_s_;
          attempts_.push_back(lost);
          if (cb_.pick_end) cb_.pick_end(lost);
          tracker_.Close(id);
          continue;
        }
      }
    }
    TrackedFruit target = *tracker_.Find(id);
    if (!choice.offset_rad.isZero()) target.best.approach_W = TurnApproach(target.best.approach_W, choice.offset_rad);
    PickAttempt attempt = Pick(target, ++tries[id]);
    attempt.phase_s = phase_s_;
    attempt.plan_wall_time_s = plan_wall_s_;
    phase_ = "move";
    attempts_.push_back(attempt);
    if (cb_.pick_end) cb_.pick_end(attempt);
    const bool planning_failed = PlanningFailed(attempt.status);
    if (!planning_failed || tries[id] >= s_.strategy.max_attempts) {
      tracker_.Close(id);
      if (!planning_failed) map_.ClearSphere(target.best.centre_W, target.best.radius + 0.02);
    }
  }
}

}  // namespace pomona
