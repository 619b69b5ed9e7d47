#include "planning/motion_planner.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "planning/urdf_loader.h"
#include "tests/planning/test_poses.h"

namespace pomona {
namespace {

using Eigen::Vector3d;


class MotionPlannerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = LoadUrdfFile(Ur5UrdfPath());
    world_ = std::make_unique<CollisionWorld>(model_, 0.01);
    goal_ = Home();
    goal_[0] += 1.2;  // the tool swings 1.2 rad about the base
    // A pillar of points where the straight joint-space swing would pass.
    Vector6d mid = Home();
    mid[0] += 0.6;
    const Vector3d p = ik_.Forward(mid).translation();
    for (double z = -0.6; z <= 0.25; z += 0.02) {
      for (double a = -0.06; a <= 0.06; a += 0.02) {
        for (double b = -0.06; b <= 0.06; b += 0.02) pillar_.push_back(p + Vector3d(a, b, z));
      }
    }
    world_->SetObstaclePoints(pillar_, 0.02);
  }
  static void SeedOnce() {
    static bool seeded = false;
    if (!seeded) MotionPlanner::Seed(7);
    seeded = true;
  }
  PlannerOptions Options(const std::string& name) const {
    PlannerOptions o;
    o.name = name;
    o.time_limit_s = 20.0;      // never the binding limit here
    o.max_iterations = 20000;
    return o;
  }
  RobotModel model_;
  Ur5Ik ik_;
  std::unique_ptr<CollisionWorld> world_;
  Vector6d goal_;
  std::vector<Vector3d> pillar_;
};

TEST_F(MotionPlannerTest, PlansAroundAnObstacleWithEveryNamedPlanner) {
  SeedOnce();
  const MotionPlanner dut(*world_, ik_);
  ASSERT_FALSE(dut.SegmentValid(Home(), goal_));  // the straight swing is blocked
  for (const char* name : {"RRTConnect", "RRTstar", "BITstar", "PRM", "LazyPRMstar", "KPIECE1"}) {
    PlannerOptions o = Options(name);
    if (std::string(name) == "RRTstar") o.params = {{"range", "1.0"}, {"goal_bias", "0.2"}};
    if (std::string(name) != "RRTConnect" && std::string(name) != "KPIECE1") o.max_iterations = 3000;
    const PlanResult r = dut.PlanToPose(Home(), ik_.Forward(goal_), o);
    ASSERT_EQ(r.status, PlanStatus::kPlanned) << name << ": " << r.detail;
    EXPECT_LT((r.path.front() - Home()).norm(), 1e-12) << name;
    EXPECT_LT((ik_.Forward(r.path.back()).translation() - ik_.Forward(goal_).translation()).norm(), 1e-6)
        << name;
    for (size_t i = 1; i < r.path.size(); ++i) {
      ASSERT_TRUE(dut.SegmentValid(r.path[i - 1], r.path[i])) << name << " segment " << i;
      EXPECT_LE((r.path[i] - r.path[i - 1]).cwiseAbs().maxCoeff(), 0.05 + 1e-9);
    }
  }
}

TEST_F(MotionPlannerTest, EveryFailureHasItsStatus) {
  SeedOnce();
  const MotionPlanner dut(*world_, ik_);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Vector3d(2.0, 0, 0);
  EXPECT_EQ(dut.PlanToPose(Home(), far, Options("RRTConnect")).status, PlanStatus::kNoIk);

  CollisionWorld boxed(model_, 0.01);
  boxed.SetObstaclePoints(pillar_, 0.02);
  const Eigen::Isometry3d X_goal = ik_.Forward(goal_);
  CollisionShape box;
  box.X_LS = Eigen::Isometry3d(Eigen::Translation3d(X_goal.translation()));
  box.size = Vector3d(0.3, 0.3, 0.3);
  boxed.AddShape(box);
  const MotionPlanner in_box(boxed, ik_);
  EXPECT_EQ(in_box.PlanToPose(Home(), X_goal, Options("RRTConnect")).status,
            PlanStatus::kGoalInCollision);
  EXPECT_EQ(in_box.PlanToConfigurations(goal_, {Home()}, Options("RRTConnect")).status,
            PlanStatus::kStartInCollision);

  // Too few iterations to get round the pillar.
  PlannerOptions starved = Options("RRTConnect");
  starved.max_iterations = 3;
  EXPECT_EQ(dut.PlanToPose(Home(), X_goal, starved).status, PlanStatus::kTimeout);

  // A straight line into the pillar is blocked; one away from it is not.
  Vector6d in_pillar = Home();
  in_pillar[0] += 0.6;
  const PlanResult blocked = dut.CartesianSegment(Home(), ik_.Forward(in_pillar));
  EXPECT_EQ(blocked.status, PlanStatus::kCartesianBlocked) << blocked.detail;
  Eigen::Isometry3d back = ik_.Forward(Home());
  back.translation() -= 0.1 * back.linear().col(2);
  const PlanResult retreat = dut.CartesianSegment(Home(), back);
  EXPECT_EQ(retreat.status, PlanStatus::kPlanned) << retreat.detail;
  EXPECT_LT((ik_.Forward(retreat.path.back()).translation() - back.translation()).norm(), 1e-6);

  // A start just past a limit (physics left the wrist 0.01 rad beyond it) is nudged back in:
  // the path begins at it, its next waypoint is valid and within MotionPlanner::kNudge.
  Vector6d past = Home(), wrist_goal = Home();
  past[5] = 2.0 * M_PI + 0.01;
  wrist_goal[5] = 2.0 * M_PI - 0.3;
  const PlanResult nudged = dut.PlanToConfigurations(past, {wrist_goal}, Options("RRTConnect"));
  ASSERT_EQ(nudged.status, PlanStatus::kPlanned) << nudged.detail;
  ASSERT_GE(nudged.path.size(), 3u);
  EXPECT_EQ(nudged.path.front(), past);
  EXPECT_TRUE(world_->IsValid(nudged.path[1]));
  EXPECT_LE((nudged.path[1] - past).cwiseAbs().maxCoeff(), MotionPlanner::kNudge + 1e-12);
  EXPECT_LT((nudged.path.back() - wrist_goal).norm(), 1e-9);

  PlannerOptions bad = Options("NoSuchPlanner");
  EXPECT_THROW(dut.PlanToPose(Home(), X_goal, bad), std::invalid_argument);
}

TEST_F(MotionPlannerTest, GoesTheLongWayRoundWhenTheShortWayIsWalled) {
  SeedOnce();
  // A wall from 1.2 m below the base to 1.5 m above, out to 1.2 m from the base axis, where a 2.75 rad swing of the
  // base would pass: the goal is reachable only by turning 2 pi - 2.75 rad the other way.
  Vector6d goal = Home();
  goal[0] -= 2.75;
  // (The UR5's arm points along -x of its base at q1 = 0.)
  const Vector3d dir(-std::cos(Home()[0] - 0.75), -std::sin(Home()[0] - 0.75), 0.0);
  std::vector<Vector3d> wall;
  for (double r = 0.1; r <= 1.2; r += 0.02) {
    for (double z = -1.2; z <= 1.5; z += 0.02) {
      if (z > 0.3 || r > 0.25) wall.push_back(r * dir + Vector3d(0, 0, z));  // round the shoulder
    }
  }
  CollisionWorld walled(model_, 0.01);
  walled.SetObstaclePoints(wall, 0.02);
  ASSERT_TRUE(walled.IsValid(Home())) << walled.Explain(Home());
  ASSERT_TRUE(walled.IsValid(goal)) << walled.Explain(goal);
  const MotionPlanner dut(walled, ik_);
  const PlanResult r = dut.PlanToConfigurations(Home(), {goal}, Options("RRTConnect"));
  ASSERT_EQ(r.status, PlanStatus::kPlanned) << r.detail;
  EXPECT_EQ(r.goal_candidates, 2);  // the goal, and the goal with the base turned the other way
  EXPECT_NEAR(r.path.back()[0], goal[0] + 2 * M_PI, 1e-9);
  for (size_t i = 1; i < r.path.size(); ++i) ASSERT_TRUE(dut.SegmentValid(r.path[i - 1], r.path[i]));
}

TEST_F(MotionPlannerTest, NearestEquivalentTurnsEachJointAsLittleAsTheLimitsAllow) {
  const MotionPlanner dut(*world_, ik_);
  const Vector6d& lo = world_->lower();
  const Vector6d& hi = world_->upper();
  Vector6d start = Home();
  start[0] = hi[0] - 0.5;  // near the top of the base joint's range
  Vector6d goal = start;
  goal[1] += 2.0 * M_PI - 0.3;  // a turn back: -0.3 rad from the start (if within the limits)
  goal[3] -= 2.0 * M_PI + 0.2;  // +- a turn: 0.2 rad below the start
  goal[0] -= 2.0 * M_PI;        // the same angle one turn down: the start's own
  goal[5] = start[5] + 0.4;     // already nearest: unchanged
  const Vector6d w = dut.NearestEquivalent(start, goal);
  for (int k = 0; k < 6; ++k) {
    ASSERT_GE(w[k], lo[k]) << k;
    ASSERT_LE(w[k], hi[k]) << k;
    EXPECT_LE(std::abs(w[k] - start[k]), M_PI + 1e-9) << k;
    EXPECT_NEAR(std::remainder(w[k] - goal[k], 2.0 * M_PI), 0.0, 1e-9) << k;  // the same angle
  }
  EXPECT_NEAR(w[0], start[0], 1e-9);
  EXPECT_NEAR(w[1], start[1] - 0.3, 1e-9);
  EXPECT_NEAR(w[3], start[3] - 0.2, 1e-9);
  EXPECT_NEAR(w[5], start[5] + 0.4, 1e-12);

  // Where the nearest equivalent lies outside the limits the joint keeps its given angle.
  Vector6d far = start;
  far[0] = start[0] - 2.0 * M_PI + 1.0;  // nearest: start + 1.0, beyond the upper limit
  EXPECT_NEAR(dut.NearestEquivalent(start, far)[0], far[0], 1e-12);
}

// Plans in a fresh child process seeded with `seed`; returns the path flattened.
std::vector<double> PlanInChild(const CollisionWorld& world, const Ur5Ik& ik, const Vector6d& goal,
                                std::uint64_t seed) {
  int fd[2];
  EXPECT_EQ(pipe(fd), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    MotionPlanner::Seed(seed);
    PlannerOptions o;
    o.max_iterations = 20000;
    o.time_limit_s = 20.0;
    const PlanResult r = MotionPlanner(world, ik).PlanToPose(Home(), ik.Forward(goal), o);
    for (const Vector6d& q : r.path) {
      if (write(fd[1], q.data(), sizeof(double) * 6) < 0) _exit(1);
    }
    _exit(0);
  }
  close(fd[1]);
  std::vector<double> out;
  double buf[6];
  while (read(fd[0], buf, sizeof(buf)) == static_cast<ssize_t>(sizeof(buf))) out.insert(out.end(), buf, buf + 6);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return out;
}

TEST_F(MotionPlannerTest, SameSeedSamePath) {
  // OMPL's generator is process-wide, so each plan runs in a fresh process.
  const std::vector<double> a = PlanInChild(*world_, ik_, goal_, 11);
  const std::vector<double> b = PlanInChild(*world_, ik_, goal_, 11);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace pomona
