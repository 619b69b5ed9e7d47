#include "harvest/harvest_loop.h"

#include <gtest/gtest.h>

#include "planning/motion_planner.h"
#include "planning/pick_geometry.h"
#include "planning/urdf_loader.h"

namespace pomona {
namespace {

using Eigen::Vector3d;

// Two fruit hanging 0.65 m in front of the arm, 0.3 m apart, no wood: the loop's own logic
// (order, retries, release spots, shaking) against a robot that does what it is told.
const Vector3d kArmBase(0.0, -1.0, 1.3);
const std::vector<Vector3d> kFruit = {{-0.15, -0.35, 1.3}, {0.15, -0.35, 1.35}};

// Executes every trajectory exactly; holds a fruit after every close unless told to miss; the
// first `stuck` moves after a release still report fingers on the fruit; the first
// `guard_stops` guarded trajectories stop halfway (a protective stop).
class FakeRobot : public Robot {
 public:
  FakeRobot(const Ur5Ik& ik, const Vector6d& q0, int stuck, bool miss) : ik_(ik), q_(q0), stuck_(stuck), miss_(miss) {}
  Eigen::VectorXd JointPositions() const override { return q_; }
  void Execute(const JointTrajectory& t) override {
    ASSERT_FALSE(t.positions.empty());
    trajectories.push_back(t);
    q_ = t.positions.back();
    if (!closed_ && stuck_now_ > 0) --stuck_now_;
  }
  bool ExecuteGuarded(const JointTrajectory& t, double force_n) override {
    EXPECT_GT(force_n, 0.0);
    guarded.push_back(trajectories.size());
    if (guard_stops <= 0) {
      Execute(t);
      return true;
    }
    --guard_stops;
    Eigen::VectorXd q, qd;
    t.Sample(0.5 * t.duration(), q, qd);
    trajectories.push_back(t);
    q_ = q;
    return false;
  }
  void SetGripper(GripperCommand command, double) override {
    commands.push_back({command, trajectories.size()});
    const bool closed = command == GripperCommand::kClose;
    if (closed_ && !closed) {
      releases.push_back(ik_.Forward(q_) * Vector3d(0.0, 0.0, kPalmToFruit + 0.04));
      release_at.push_back(trajectories.size());
      stuck_now_ = stuck_;
    }
    closed_ = closed;
  }
  GraspState grasp_state() const override {
    GraspState g;
    g.holding = closed_ && !miss_;
    g.fingers_in_contact = g.holding ? 3 : (stuck_now_ > 0 ? 2 : 0);
    return g;
  }
  RgbdFrame Capture(const std::string& camera) override {
    // A 40 x 30 frame; each fruit is a 4 x 4 patch with depth (the fake detector's masks). With
    // wrist_depth set, a wrist frame looks at the fruit from 0.45 m and has that depth all over.
    ++captures[camera];
    RgbdFrame f;
    f.camera = camera;
    f.intrinsics = CameraIntrinsics::FromHorizontalFov(40, 30, 1.0);
    if (camera == "wrist" && wrist_depth > 0.0f) {
      f.X_WC = LookAt(kArmBase + Vector3d(0.0, 0.2, 0.0), 0.5 * (kFruit[0] + kFruit[1]));
      f.depth = Image<float>(40, 30, 1, wrist_depth);
      return f;
    }
    f.X_WC.translation() = kArmBase + Vector3d(0.0, 0.0, 0.3);
    f.depth = Image<float>(40, 30, 1);
    for (int k = 0; k < static_cast<int>(kFruit.size()); ++k) {
      for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 4; ++x) f.depth.data[(y + 4) * 40 + x + 10 * k] = 1.0f;
      }
    }
    return f;
  }
  float wrist_depth = 0.0f;
  std::map<std::string, int> captures;  // frames taken, by camera
  std::vector<JointTrajectory> trajectories;
  std::vector<Vector3d> releases;   // where a held fruit's centre is (B) at each release
  std::vector<size_t> release_at;   // trajectories executed before it
  std::vector<std::pair<GripperCommand, size_t>> commands;  // each gripper command, trajectories before it
  std::vector<size_t> guarded;      // the index of each guarded trajectory
  int guard_stops = 0;

 private:
  const Ur5Ik& ik_;
  Eigen::VectorXd q_;
  int stuck_, stuck_now_ = 0;
  bool miss_;
  bool closed_ = false;
};

class FakeDetector : public Detector {
 public:
  std::vector<Detection> Detect(const RgbdFrame& frame) const override {
    std::vector<Detection> out;
    if (frame.camera == "wrist" && blind_wrist) return out;
    if (frame.camera == "base") ++base_frames;
    for (int k = 0; k < static_cast<int>(kFruit.size()); ++k) {
      if (k == 1 && base_frames < second_from) continue;
      Detection d;
      for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 4; ++x) d.pixels.push_back((y + 4) * 40 + x + 10 * k);
      }
      d.label = k;
      d.score = 1.0;
      out.push_back(d);
    }
    return out;
  }
  std::vector<int> ObstaclePixels(const RgbdFrame&, const std::vector<Detection>&, bool) const override { return {}; }
  bool blind_wrist = false;  // the wrist camera sees no fruit
  int second_from = 0;       // the base camera sees the second fruit from its frame of this number on
  mutable int base_frames = 0;
};

class FakeEstimator : public GraspEstimator {
 public:
  GraspEstimate Estimate(const GraspInput& in) override {
    GraspEstimate e;
    e.ok = true;
    e.centre_W = kFruit[in.detection->label];
    e.approach_W = Vector3d::UnitY();
    e.radius = 0.04;
    e.view_distance_m = 1.0;
    e.camera = in.frame->camera;
    return e;
  }
};

class HarvestLoopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    s_ = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/quickstart.yaml");
    s_.strategy.kind = StrategyKind::kGlobal;
    s_.planner.max_iterations = 20000;
    s_.planner.time_limit_s = 30.0;
    model_ = LoadUrdfFile(Ur5UrdfPath());
    setup_.X_WB = Eigen::Translation3d(kArmBase) * Eigen::Isometry3d::Identity();
    setup_.base = RobotBaseShapes(kArmBase.z(), Vector3d(-0.35, -1.35, 1.45));
    MotionPlanner::Seed(1);
  }
  Scenario s_;
  RobotModel model_;
  Ur5Ik ik_;
  HarvestSetup setup_;
  FakeDetector detector_;
  FakeEstimator estimator_;
};

TEST_F(HarvestLoopTest, PicksEachFruitAndReleasesThemAtDifferentSpotsOverTheBin) {
  FakeRobot robot(ik_, HomeConfiguration(ik_), 0, false);
  HarvestLoop loop(robot, detector_, estimator_, model_, ik_, s_, setup_);
  loop.Run({});
  ASSERT_EQ(loop.attempts().size(), 2u);
  for (const PickAttempt& a : loop.attempts()) EXPECT_EQ(a.status, PickStatus::kPicked) << a.detail;
  // Nearest first: the lower fruit (key: horizontal distance + 0.3 z).
  EXPECT_NEAR(loop.attempts()[0].estimate.centre_W.z(), kFruit[0].z(), 1e-12);
  ASSERT_EQ(robot.releases.size(), 2u);
  const Eigen::AlignedBox3d& bin = setup_.base.bin_inside;
  for (const Vector3d& p : robot.releases) {
    EXPECT_GT(p.x(), bin.min().x());
    EXPECT_LT(p.x(), bin.max().x());
    EXPECT_GT(p.y(), bin.min().y());
    EXPECT_LT(p.y(), bin.max().y());
    EXPECT_NEAR(p.z(), bin.max().z() + 0.22 - kPalmToFruit - 0.04, 1e-6);  // the fingertips clear a pile at the rim
  }
  // Two spots of the 3 x 3 grid (0.3 of the bin's width apart at least).
  EXPECT_GT((robot.releases[0] - robot.releases[1]).head<2>().norm(), 0.3 * bin.sizes().x() - 1e-9);
  EXPECT_TRUE(robot.guarded.empty());  // unguarded by default
  // Each pick: open for the approach, close, let go with the fingers wide, and back to the
  // approach width before the next move.
  using G = GripperCommand;
  ASSERT_EQ(robot.commands.size(), 8u);
  for (size_t k = 0; k < 8; k += 4) {
    EXPECT_EQ(robot.commands[k].first, G::kOpen);
    EXPECT_EQ(robot.commands[k + 1].first, G::kClose);
    EXPECT_EQ(robot.commands[k + 2].first, G::kRelease);
    EXPECT_EQ(robot.commands[k + 3].first, G::kOpen);
    EXPECT_EQ(robot.commands[k + 3].second, robot.commands[k + 2].second);  // no move in between
  }
  // Each attempt's phases: its motions (all but the first, the scan's) and gripper waits.
  double motions = 0.0, phases = 0.0;
  for (size_t k = 1; k < robot.trajectories.size(); ++k) motions += robot.trajectories[k].duration();
  for (const PickAttempt& a : loop.attempts()) {
    EXPECT_DOUBLE_EQ(a.phase_s.at("close"), s_.strategy.grasp_close_s);
    EXPECT_DOUBLE_EQ(a.phase_s.at("release"), 0.3);
    for (const char* phase : {"transit", "approach", "pull_carry"}) EXPECT_GT(a.phase_s.at(phase), 0.1) << phase;
    for (const auto& [phase, t] : a.phase_s) phases += phase == "close" || phase == "release" ? 0.0 : t;
  }
  EXPECT_NEAR(phases, motions, 1e-9);
  // The pull and carry before each release: the wrist ends turned by strategy.pull_twist_deg.
  for (size_t k : robot.release_at) {
    const JointTrajectory& t = robot.trajectories[k - 1];
    EXPECT_NEAR(std::abs(t.positions.back()[5] - t.positions.front()[5]), s_.strategy.pull_twist_deg * M_PI / 180.0, 1e-6);
  }
}

TEST_F(HarvestLoopTest, AFruitStuckInTheOpenGripperIsShakenLoose) {
  // Still touching the fingers for two moves after each release: two shakes (the last wrist
  // joint out by 1 rad and back), then on to the next fruit.
  FakeRobot robot(ik_, HomeConfiguration(ik_), 2, false);
  HarvestLoop loop(robot, detector_, estimator_, model_, ik_, s_, setup_);
  loop.Run({});
  ASSERT_EQ(robot.releases.size(), 2u);
  const size_t first = robot.release_at[0];
  ASSERT_GT(robot.trajectories.size(), first + 2);
  for (size_t k = first; k < first + 2; ++k) {
    const JointTrajectory& t = robot.trajectories[k];
    double out = 0.0;
    for (const Eigen::VectorXd& q : t.positions) {
      EXPECT_NEAR((q - t.positions.front()).head<5>().norm(), 0.0, 1e-9);  // only the last joint
      out = std::max(out, std::abs(q[5] - t.positions.front()[5]));
    }
    EXPECT_GT(out, 0.9);  // the timing's blends may round the turn-back a little
    EXPECT_LT(out, 1.0 + 1e-6);
    EXPECT_NEAR((t.positions.back() - t.positions.front()).norm(), 0.0, 1e-9);  // back where it was
  }
  // Then the fingers go back to the approach width, and the move after that is a real one (to
  // the next pick), not a third shake.
  ASSERT_GE(robot.commands.size(), 4u);
  EXPECT_EQ(robot.commands[3].first, GripperCommand::kOpen);
  EXPECT_EQ(robot.commands[3].second, first + 2);
  const JointTrajectory& next = robot.trajectories[first + 2];
  EXPECT_GT((next.positions.back() - next.positions.front()).head<5>().norm(), 0.01);
  EXPECT_EQ(loop.attempts().size(), 2u);
}

TEST_F(HarvestLoopTest, AnApproachStoppedByTheGuardBacksOutAndComesInFromAnotherDirection) {
  s_.strategy.guard_force_n = 30.0;
  FakeRobot robot(ik_, HomeConfiguration(ik_), 0, false);
  robot.guard_stops = 1;
  HarvestLoop loop(robot, detector_, estimator_, model_, ik_, s_, setup_);
  loop.Run({});
  ASSERT_EQ(loop.attempts().size(), 2u);
  for (const PickAttempt& a : loop.attempts()) EXPECT_EQ(a.status, PickStatus::kPicked) << a.detail;
  EXPECT_GT(loop.attempts()[0].phase_s.at("back_out"), 0.0);
  EXPECT_EQ(loop.attempts()[1].phase_s.count("back_out"), 0u);
  // Each approach is guarded: the stopped one, the next one of the first fruit, the second's.
  ASSERT_EQ(robot.guarded.size(), 3u);
  const JointTrajectory& stopped = robot.trajectories[robot.guarded[0]];
  const JointTrajectory& back = robot.trajectories[robot.guarded[0] + 1];
  Eigen::VectorXd half, qd;
  stopped.Sample(0.5 * stopped.duration(), half, qd);
  // Back out from where it stopped to where that motion began.
  EXPECT_LT((back.positions.front() - half).norm(), 1e-9);
  EXPECT_LT((back.positions.back() - stopped.positions.front()).norm(), 1e-9);
  // The new approach (its grasp pose's tool axis) is over 20 deg from the stopped one, within
  // 45 deg of the estimate (+y).
  const JointTrajectory& next = robot.trajectories[robot.guarded[1]];
  const Vector3d a0 = ik_.Forward(stopped.positions.back()).linear().col(2);
  const Vector3d a1 = ik_.Forward(next.positions.back()).linear().col(2);
  EXPECT_LT(a0.dot(a1), std::cos(20.0 * M_PI / 180.0) + 1e-9);
  EXPECT_GT(a1.dot(Vector3d::UnitY()), std::cos(45.0 * M_PI / 180.0) - 1e-9);
  // The gripper closed only once per fruit.
  int closes = 0;
  for (const auto& c : robot.commands) closes += c.first == GripperCommand::kClose;
  EXPECT_EQ(closes, 2);
}

TEST_F(HarvestLoopTest, ApproachesThatTouchWoodEveryTimeAreGivenUpAfterThreeTries) {
  FakeRobot robot(ik_, HomeConfiguration(ik_), 0, false);
  robot.guard_stops = 100;
  s_.strategy.guard_force_n = 30.0;
  s_.strategy.max_attempts = 1;
  HarvestLoop loop(robot, detector_, estimator_, model_, ik_, s_, setup_);
  loop.Run({});
  ASSERT_EQ(loop.attempts().size(), 2u);
  for (const PickAttempt& a : loop.attempts()) {
    EXPECT_EQ(a.status, PickStatus::kNoPath);
    EXPECT_NE(a.detail.find("protective stop"), std::string::npos) << a.detail;
  }
  EXPECT_EQ(robot.guarded.size(), 6u);  // three approaches each
  for (const auto& c : robot.commands) EXPECT_NE(c.first, GripperCommand::kClose);
}

TEST_F(HarvestLoopTest, AMissedGraspIsNotPickedAndNotTriedAgain) {
  FakeRobot robot(ik_, HomeConfiguration(ik_), 0, true);
  HarvestLoop loop(robot, detector_, estimator_, model_, ik_, s_, setup_);
  loop.Run({});
  // The pull runs on to the bin; an empty gripper there is not_held, and the fruit, grasped at
  // once, is closed (the loop ends after one attempt each).
  ASSERT_EQ(loop.attempts().size(), 2u);
  for (const PickAttempt& a : loop.attempts()) EXPECT_EQ(a.status, PickStatus::kNotHeld);
  ASSERT_EQ(robot.releases.size(), 2u);
  // No shaking: nothing touches the open fingers.
  EXPECT_EQ(robot.trajectories.size(), robot.release_at.back() + 0u);
}

TEST_F(HarvestLoopTest, ACloseViewThatMissesItsTargetClosesItAsLostOnlyWhereItSeesThroughItsPlace) {
  // global_to_local, and no close view sees a fruit again: where the depth at a target's place
  // lies beyond it (3 m), it is gone and closed as lost (nothing grasped); where something
  // nearer hides it (0.2 m: a leaf in front of the camera), it is picked from the base view.
  s_.strategy.kind = StrategyKind::kGlobalToLocal;
  detector_.blind_wrist = true;
  for (float depth : {3.0f, 0.2f}) {
    FakeRobot robot(ik_, HomeConfiguration(ik_), 0, false);
    robot.wrist_depth = depth;
    HarvestLoop loop(robot, detector_, estimator_, model_, ik_, s_, setup_);
    loop.Run({});
    ASSERT_EQ(loop.attempts().size(), 2u) << depth;
    for (const PickAttempt& a : loop.attempts()) EXPECT_EQ(a.status, depth > 1.0f ? PickStatus::kLost : PickStatus::kPicked) << depth;
    EXPECT_EQ(robot.releases.size(), depth > 1.0f ? 0u : 2u);
  }
}

TEST_F(HarvestLoopTest, OnceItsTargetsAreDoneTheBaseCameraLooksAgainForFruitItMissed) {
  // global_to_local; the base camera sees the second fruit only from its second frame on (as
  // if the first hid it). Without a rescan it is never found; with one, the base camera looks
  // again once the first fruit is picked, and it is picked too. A rescan that finds nothing new
  // ends the episode however many more are allowed. Each rescan's wrist views: the local
  // sweep's middle and bottom rows, four each.
  s_.strategy.kind = StrategyKind::kGlobalToLocal;
  detector_.blind_wrist = true;
  detector_.second_from = 2;
  std::map<int, int> wrist_frames;  // by rescans allowed
  for (int rescans : {0, 1, 3}) {
    s_.strategy.rescans = rescans;
    detector_.base_frames = 0;
    FakeRobot robot(ik_, HomeConfiguration(ik_), 0, false);
    robot.wrist_depth = 0.2f;  // the close views do not see the fruit, something nearer hides them
    HarvestLoop loop(robot, detector_, estimator_, model_, ik_, s_, setup_);
    loop.Run({});
    ASSERT_EQ(loop.attempts().size(), rescans > 0 ? 2u : 1u) << rescans;
    for (const PickAttempt& a : loop.attempts()) EXPECT_EQ(a.status, PickStatus::kPicked) << rescans << " " << a.detail;
    EXPECT_NEAR(loop.attempts()[0].estimate.centre_W.z(), kFruit[0].z(), 1e-12);
    EXPECT_EQ(detector_.base_frames, std::min(rescans, 2) + 1) << rescans;
    EXPECT_EQ(robot.captures["base"], detector_.base_frames) << rescans;
    EXPECT_EQ(robot.releases.size(), loop.attempts().size());
    wrist_frames[rescans] = robot.captures["wrist"];
  }
  // Per rescan up to eight wrist views (a view the arm cannot take is left out), and
  // the close view of the fruit the first rescan found.
  const int per_rescan = wrist_frames[1] - wrist_frames[0] - 1;
  EXPECT_GE(per_rescan, 6);
  EXPECT_LE(per_rescan, 8);
  EXPECT_EQ(wrist_frames[3], wrist_frames[0] + 2 * per_rescan + 1);
}

// Counts the wrist views and the trajectories executed before each; the global-to-local upper
// sweep's views (the flange 0.5 m above the arm base, facing the row) have no depth: they see
// nothing, and are counted apart.
class ViewCounter : public FakeRobot {
 public:
  ViewCounter(const Ur5Ik& ik, const Vector6d& q0) : FakeRobot(ik, q0, 0, false), ik_(ik) {}
  RgbdFrame Capture(const std::string& camera) override {
    RgbdFrame f = FakeRobot::Capture(camera);
    if (camera != "wrist") return f;
    const Eigen::Isometry3d X = ik_.Forward(Vector6d(JointPositions()));
    if (std::abs(X.translation().z() - 0.5) < 1e-3 && X.linear().col(2).y() > 1.0 - 1e-6) {
      f.depth = Image<float>(f.depth.width, f.depth.height, 1);
      sweep_views.push_back(X.translation());
    } else {
      wrist_views.push_back(trajectories.size());
    }
    return f;
  }
  std::vector<size_t> wrist_views;
  std::vector<Vector3d> sweep_views;  // flange positions, arm base frame

 private:
  const Ur5Ik& ik_;
};

// The fake estimates, with the camera that made them and its distance.
class ViewEstimator : public FakeEstimator {
 public:
  GraspEstimate Estimate(const GraspInput& in) override {
    GraspEstimate e = FakeEstimator::Estimate(in);
    e.camera_W = in.frame->X_WC.translation();
    e.view_distance_m = (e.centre_W - e.camera_W).norm();
    return e;
  }
};

TEST_F(HarvestLoopTest, ATargetAWristViewAlreadySawFromNearItsOwnCloseViewGetsNoViewOfItsOwn) {
  // global_to_local; every wrist frame comes from 0.2 m in front of the arm, about 0.475 m from
  // both fruit and 18 deg off their approach (+y). After the first target's close view, the
  // second was seen from within view_distance_m + 0.2 m and 30 deg: at view_distance_m 0.4 it
  // gets no close view of its own, at 0.25 (limit 0.45 m) it does.
  ViewEstimator estimator;
  s_.strategy.kind = StrategyKind::kGlobalToLocal;
  s_.strategy.rescans = 0;  // its wrist views would count too
  for (double view : {0.4, 0.25}) {
    s_.strategy.view_distance_m = view;
    ViewCounter robot(ik_, HomeConfiguration(ik_));
    robot.wrist_depth = 0.45f;
    HarvestLoop loop(robot, detector_, estimator, model_, ik_, s_, setup_);
    loop.Run({});
    ASSERT_EQ(loop.attempts().size(), 2u) << view;
    for (const PickAttempt& a : loop.attempts()) EXPECT_EQ(a.status, PickStatus::kPicked) << view << " " << a.detail;
    const bool skipped = view > 0.3;
    EXPECT_EQ(robot.wrist_views.size(), skipped ? 1u : 2u) << view;
    // First the upper sweep: four views 0.3 m apart along the row, from the scan pose's side.
    ASSERT_EQ(robot.sweep_views.size(), 4u) << view;
    for (size_t k = 0; k < 4; ++k) EXPECT_NEAR(robot.sweep_views[k].x(), 0.45 - 0.3 * k, 1e-3) << view;
    EXPECT_GT(loop.attempts()[0].phase_s.count("view"), 0u) << view;
    EXPECT_EQ(loop.attempts()[1].phase_s.count("view"), skipped ? 0u : 1u) << view;
  }
}

TEST_F(HarvestLoopTest, FromACloseViewOnTheApproachLineTheArmGoesStraightOnIntoTheGrasp) {
  // The close view lies view_distance_m back along the approach: the transit to the pre-grasp
  // pose is straight and runs on into the approach as one motion, the flange on the line from
  // the view to the grasp pose (within 1 mm) and ending at the grasp pose.
  ViewEstimator estimator;
  s_.strategy.kind = StrategyKind::kGlobalToLocal;
  ViewCounter robot(ik_, HomeConfiguration(ik_));
  robot.wrist_depth = 0.45f;
  HarvestLoop loop(robot, detector_, estimator, model_, ik_, s_, setup_);
  loop.Run({});
  ASSERT_FALSE(loop.attempts().empty());
  const PickAttempt& first = loop.attempts()[0];
  EXPECT_EQ(first.status, PickStatus::kPicked) << first.detail;
  EXPECT_GT(first.phase_s.count("view"), 0u);
  EXPECT_GT(first.phase_s.count("transit"), 0u);
  EXPECT_EQ(first.phase_s.count("approach"), 0u);  // no separate approach motion
  ASSERT_FALSE(robot.wrist_views.empty());
  ASSERT_GT(robot.trajectories.size(), robot.wrist_views[0]);
  const JointTrajectory& in = robot.trajectories[robot.wrist_views[0]];
  auto flange = [&](const Eigen::VectorXd& q) -> Vector3d { return setup_.X_WB * ik_.Forward(Vector6d(q)).translation(); };
  const Vector3d c = first.estimate.centre_W, a = first.estimate.approach_W;
  const Vector3d view = c - a * s_.strategy.view_distance_m;
  const Vector3d grasp = c - a * (first.estimate.radius + kPalmToFruit);
  EXPECT_NEAR((flange(in.positions.front()) - view).norm(), 0.0, 1e-3);
  EXPECT_NEAR((flange(in.positions.back()) - grasp).norm(), 0.0, 1e-3);
  const Vector3d line = (grasp - view).normalized();
  for (const Eigen::VectorXd& q : in.positions) {
    const Vector3d d = flange(q) - view;
    EXPECT_LT((d - d.dot(line) * line).norm(), 1e-3);
  }
}

// The base camera looks at the two fruit from beside the arm: each fruit's front as a 3 x 3
// mask, a ring of rim pixels round the second fruit outside its mask (on its surface, but not
// fruit-coloured), a flying pixel in front of the first, and a wall 0.2 m behind both.
class ViewRobot : public FakeRobot {
 public:
  using FakeRobot::FakeRobot;
  static Eigen::Isometry3d Camera() { return LookAt(kArmBase + Vector3d(0.0, 0.3, 0.2), 0.5 * (kFruit[0] + kFruit[1])); }
  static Eigen::Vector2i PixelOf(const Vector3d& p_W, double& z) {
    const Vector3d p_C = Camera().inverse() * p_W;
    z = p_C.z();
    const Eigen::Vector2d uv = Intrinsics().Project(p_C);
    return {static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y()))};
  }
  static CameraIntrinsics Intrinsics() { return CameraIntrinsics::FromHorizontalFov(40, 30, 1.0); }
  RgbdFrame Capture(const std::string& camera) override {
    if (camera != "base") return FakeRobot::Capture(camera);
    RgbdFrame f;
    f.camera = camera;
    f.intrinsics = Intrinsics();
    f.X_WC = Camera();
    double z0, z1;
    const Eigen::Vector2i c0 = PixelOf(kFruit[0], z0), c1 = PixelOf(kFruit[1], z1);
    f.depth = Image<float>(40, 30, 1, static_cast<float>(0.5 * (z0 + z1) + 0.2));
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        const bool mask = std::abs(dx) <= 1 && std::abs(dy) <= 1;
        if (mask) f.depth.at(c0.x() + dx, c0.y() + dy) = static_cast<float>(z0 - 0.035);
        f.depth.at(c1.x() + dx, c1.y() + dy) = static_cast<float>(z1 - (mask ? 0.035 : 0.02));
      }
    }
    f.depth.at(c0.x() - 4, c0.y()) = static_cast<float>(z0 - 0.1);  // the flying pixel
    return f;
  }
};

// Each fruit's mask: the 3 x 3 pixels round its projection in the base view; every other pixel
// with depth is an obstacle pixel.
class ViewDetector : public FakeDetector {
 public:
  std::vector<Detection> Detect(const RgbdFrame& frame) const override {
    if (frame.camera != "base") return FakeDetector::Detect(frame);
    std::vector<Detection> out;
    for (int k = 0; k < 2; ++k) {
      double z;
      const Eigen::Vector2i c = ViewRobot::PixelOf(kFruit[k], z);
      Detection d;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) d.pixels.push_back((c.y() + dy) * 40 + c.x() + dx);
      }
      d.label = k;
      d.score = 1.0;
      out.push_back(d);
    }
    return out;
  }
  std::vector<int> ObstaclePixels(const RgbdFrame& frame, const std::vector<Detection>& fruit, bool) const override {
    std::vector<bool> taken(frame.depth.data.size(), false);
    for (const Detection& d : fruit) {
      for (int i : d.pixels) taken[i] = true;
    }
    std::vector<int> out;
    for (size_t i = 0; i < taken.size(); ++i) {
      if (!taken[i] && frame.depth.data[i] > 0.0f) out.push_back(static_cast<int>(i));
    }
    return out;
  }
};

// Approaches along +y from clean inputs and along -y from inputs with an obstacle point within
// 5 cm of a fruit's centre (on a fruit) or within 3 cm of the flying pixel's place; counts both.
class CheckingEstimator : public FakeEstimator {
 public:
  GraspEstimate Estimate(const GraspInput& in) override {
    GraspEstimate e = FakeEstimator::Estimate(in);
    if (in.frame->camera != "base") return e;
    double z;
    const Eigen::Vector2i c = ViewRobot::PixelOf(kFruit[0], z);
    const Vector3d flying =
        in.frame->X_WC * in.frame->intrinsics.Backproject(c.x() - 4, c.y(), static_cast<float>(z - 0.1));
    bool dirty = false;
    for (const Vector3d& p : in.obstacles_W) {
      const bool on = (p - kFruit[0]).norm() < 0.05 || (p - kFruit[1]).norm() < 0.05;
      const bool fly = (p - flying).norm() < 0.03;
      on_fruit += on;
      flying_seen += fly;
      dirty = dirty || on || fly;
    }
    wall_points = std::min(wall_points, static_cast<int>(in.obstacles_W.size()));
    if (dirty) e.approach_W = -Vector3d::UnitY();
    return e;
  }
  int on_fruit = 0, flying_seen = 0, wall_points = 1 << 30;
};

TEST_F(HarvestLoopTest, TheEstimatorGetsNoObstaclePointsOnTheFramesFruitNorFlyingPixels) {
  s_.map.min_points = 1;  // one frame's single points are occupied: only the loop's filters drop any
  ViewRobot robot(ik_, HomeConfiguration(ik_), 0, false);
  ViewDetector detector;
  CheckingEstimator estimator;
  HarvestLoop loop(robot, detector, estimator, model_, ik_, s_, setup_);
  loop.Run({});
  ASSERT_EQ(loop.seen().size(), 2u);
  for (const auto& [id, e] : loop.seen()) EXPECT_GT(e.approach_W.y(), 0.5) << id;  // from clean inputs
  EXPECT_GT(estimator.on_fruit, 0);       // the first estimates (before the spheres were known) had the rim
  EXPECT_EQ(estimator.flying_seen, 0);    // never: it has no neighbour at its depth
  EXPECT_GT(estimator.wall_points, 20);   // the wall stays, in every input
}

// ViewDetector's obstacles, of which the top ten rows are foliage (left out when foliage is
// ignored, as the map does by default).
class FoliageDetector : public ViewDetector {
 public:
  static constexpr int kFoliageRows = 10;
  std::vector<int> ObstaclePixels(const RgbdFrame& frame, const std::vector<Detection>& fruit,
                                  bool ignore_foliage) const override {
    std::vector<int> out = ViewDetector::ObstaclePixels(frame, fruit, false);
    if (ignore_foliage) out.erase(std::remove_if(out.begin(), out.end(), [](int i) { return i / 40 < kFoliageRows; }), out.end());
    return out;
  }
};

// Records, of the base frame's estimates, the fewest foliage points and those that do not
// project into the foliage rows, and the obstacle points that do.
class FoliageEstimator : public FakeEstimator {
 public:
  explicit FoliageEstimator(bool uses) : uses_(uses) {}
  bool UsesFoliage() const override { return uses_; }
  GraspEstimate Estimate(const GraspInput& in) override {
    if (in.frame->camera == "base") {
      auto row = [&](const Vector3d& p_W) { return in.frame->intrinsics.Project(in.frame->X_WC.inverse() * p_W).y(); };
      fewest = std::min(fewest, static_cast<int>(in.foliage_W.size()));
      most = std::max(most, static_cast<int>(in.foliage_W.size()));
      for (const Vector3d& p : in.foliage_W) stray_foliage += row(p) > FoliageDetector::kFoliageRows + 0.5;
      for (const Vector3d& p : in.obstacles_W) leaves_as_obstacles += row(p) < FoliageDetector::kFoliageRows - 0.5;
    }
    return FakeEstimator::Estimate(in);
  }
  int fewest = 1 << 30, most = 0, stray_foliage = 0, leaves_as_obstacles = 0;

 private:
  bool uses_;
};

// An estimator that reads foliage gets the leaves' points within 0.3 m of each fruit, apart from
// its obstacle points; one that does not gets none.
TEST_F(HarvestLoopTest, AnEstimatorThatReadsFoliageGetsTheLeavesApartFromTheObstacles) {
  s_.map.min_points = 1;
  for (const bool uses : {true, false}) {
    ViewRobot robot(ik_, HomeConfiguration(ik_), 0, false);
    FoliageDetector detector;
    FoliageEstimator estimator(uses);
    HarvestLoop loop(robot, detector, estimator, model_, ik_, s_, setup_);
    loop.Run({});
    ASSERT_EQ(loop.seen().size(), 2u);
    if (uses) {
      EXPECT_GT(estimator.fewest, 20);  // of the 400 foliage pixels, those within 0.3 m
    } else {
      EXPECT_EQ(estimator.most, 0);
    }
    EXPECT_EQ(estimator.stray_foliage, 0);
    EXPECT_EQ(estimator.leaves_as_obstacles, 0);
  }
}

// The base camera looks at the arm itself, 0.4 m from its forearm's elbow housing (outside the
// collision cylinder, inside the visual mesh): the housing's pixel, and a wall 0.3 m behind it
// everywhere else.
class SelfViewRobot : public FakeRobot {
 public:
  SelfViewRobot(const Ur5Ik& ik, const RobotModel& model) : FakeRobot(ik, HomeConfiguration(ik), 0, false), model_(model) {}
  // The housing's point (world) at q; the camera looks at it from 0.4 m out of the link.
  Eigen::Isometry3d Link3(const Eigen::VectorXd& q) const {
    return Eigen::Translation3d(kArmBase) * RobotModel::ForwardKinematics(model_.Chain("base_link", "link3"), q.head(3));
  }
  Vector3d Housing(const Eigen::VectorXd& q) const { return Link3(q) * Vector3d(-0.2, 0.0, 0.11); }
  Eigen::Isometry3d Camera(const Eigen::VectorXd& q) const {
    return LookAt(Housing(q) + 0.4 * Link3(q).linear().col(2), Housing(q));
  }
  static constexpr int kX = 20, kY = 15;  // the housing's pixel
  RgbdFrame Capture(const std::string& camera) override {
    RgbdFrame f;
    f.camera = camera;
    f.intrinsics = CameraIntrinsics::FromHorizontalFov(40, 30, 1.0);
    f.X_WC = Camera(JointPositions());
    f.depth = Image<float>(40, 30, 1, 0.7f);
    f.depth.at(kX, kY) = 0.4f;
    captured.push_back(f);
    return f;
  }
  std::vector<RgbdFrame> captured;

 private:
  const RobotModel& model_;
};

// No fruit; every pixel with depth is an obstacle pixel.
class ObstacleOnlyDetector : public FakeDetector {
 public:
  std::vector<Detection> Detect(const RgbdFrame&) const override { return {}; }
  std::vector<int> ObstaclePixels(const RgbdFrame& frame, const std::vector<Detection>&, bool) const override {
    std::vector<int> out;
    for (size_t i = 0; i < frame.depth.data.size(); ++i) {
      if (frame.depth.data[i] > 0.0f) out.push_back(static_cast<int>(i));
    }
    return out;
  }
};

TEST_F(HarvestLoopTest, TheRobotsOwnPixelsStayOutOfTheMap) {
  s_.map.min_points = 1;  // one point occupies a leaf: only the loop's filter keeps any out
  SelfViewRobot robot(ik_, model_);
  ObstacleOnlyDetector detector;
  HarvestLoop loop(robot, detector, estimator_, model_, ik_, s_, setup_);
  loop.Run({});
  ASSERT_EQ(robot.captured.size(), 1u);
  const RgbdFrame& f = robot.captured[0];
  auto point = [&](int x, int y) { return f.X_WC * f.intrinsics.Backproject(x, y, f.depth.at(x, y)); };
  const Points occupied = loop.map().OccupiedCentres();
  auto nearest = [&](const Vector3d& p) {
    double d = 1e9;
    for (const Vector3d& o : occupied) d = std::min(d, (o - p).norm());
    return d;
  };
  // The housing's pixel is the arm (outside its collision shapes, which alone would keep it); the
  // wall stays, but not within 2 px of the arm's pixel (where a silhouette's edge has flying
  // depths).
  const Vector3d housing = point(SelfViewRobot::kX, SelfViewRobot::kY);
  EXPECT_LT((housing - robot.Housing(robot.JointPositions())).norm(), 0.012);  // half a pixel off-centre
  EXPECT_GT(nearest(housing), 0.05);
  EXPECT_GT(nearest(point(SelfViewRobot::kX + 2, SelfViewRobot::kY)), 0.015);
  EXPECT_LT(nearest(point(SelfViewRobot::kX + 3, SelfViewRobot::kY)), 0.02);
  EXPECT_LT(nearest(point(5, 5)), 0.02);
  EXPECT_GT(occupied.size(), 400u);
}

}  // namespace
}  // namespace pomona

namespace pomona {
namespace {

// The least distance of the flange and of a point 12 cm ahead of it on the tool axis (the
// fingertips) from the line y = -0.5, z = 1.3 (world) over every trajectory, each densely
// interpolated in joint space.
double ClosestToLine(const Ur5Ik& ik, const Vector3d& arm_base, const std::vector<JointTrajectory>& trajectories) {
  double best = 1e9;
  for (const JointTrajectory& t : trajectories) {
    for (size_t k = 0; k + 1 < t.positions.size(); ++k) {
      for (int j = 0; j <= 20; ++j) {
        const Vector6d q = t.positions[k] + (t.positions[k + 1] - t.positions[k]) * (j / 20.0);
        const Eigen::Isometry3d X_BT = ik.Forward(q);
        for (double ahead : {0.0, 0.12}) {
          const Vector3d p = arm_base + X_BT.translation() + X_BT.linear().col(2) * ahead;
          best = std::min(best, std::hypot(p.y() + 0.5, p.z() - 1.3));
        }
      }
    }
  }
  return best;
}

TEST_F(HarvestLoopTest, AKnownWireAcrossTheApproachIsAvoidedLikeAMappedObstacle) {
  // Without it the arm's straight approach to the lower fruit runs through where it will be.
  {
    FakeRobot robot(ik_, HomeConfiguration(ik_), 0, false);
    HarvestLoop loop(robot, detector_, estimator_, model_, ik_, s_, setup_);
    loop.Run({});
    ASSERT_LT(ClosestToLine(ik_, kArmBase, robot.trajectories), 0.02);
  }
  MotionPlanner::Seed(1);
  setup_.known_lines.push_back({Vector3d(-1.0, -0.5, 1.3), Vector3d(1.0, -0.5, 1.3)});
  FakeRobot robot(ik_, HomeConfiguration(ik_), 0, false);
  HarvestLoop loop(robot, detector_, estimator_, model_, ik_, s_, setup_);
  loop.Run({});
  // Every motion keeps its flange and fingertips clear of the wire (planner padding and half a
  // voxel), and the fruit are still picked, from above or below it.
  EXPECT_GT(ClosestToLine(ik_, kArmBase, robot.trajectories), 0.01);
  int picked = 0;
  for (const PickAttempt& a : loop.attempts()) picked += a.status == PickStatus::kPicked;
  EXPECT_EQ(picked, 2);
}

}  // namespace
}  // namespace pomona
