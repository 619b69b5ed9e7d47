#include "sim/sim_robot.h"

#include <gtest/gtest.h>

#include "planning/ur5_ik.h"
#include "planning/urdf_loader.h"
#include "sim/world_impl.h"

#include <limits>

namespace pomona {
namespace {

using Eigen::Vector3d;

class SimRobotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = LoadUrdfFile(Ur5UrdfPath());
    X_WB_ = Eigen::Isometry3d(Eigen::Translation3d(0.0, -1.0, 1.3));
    home_.resize(6);
    home_ << 1.5708, -1.3, 1.6, -1.9, -1.5708, 0.0;
  }
  Eigen::VectorXd Limits(double (RobotJoint::*field)) const {
    const KinematicChain arm = model_.Chain("base_link", "tool0");
    Eigen::VectorXd v(6);
    for (int k = 0; k < 6; ++k) v[k] = arm.joints[arm.moving[k]]->*field;
    return v;
  }
  // The flange's pose at home_.
  Eigen::Isometry3d HomeTool() {
    World probe(empty_, physics_);
    SimRobot r(probe, model_, X_WB_, GripperConfig{}, home_);
    return r.LinkPose("tool0");
  }
  RobotModel model_;
  Eigen::Isometry3d X_WB_;
  Eigen::VectorXd home_;
  Orchard empty_;
  PhysicsConfig physics_;
};

TEST_F(SimRobotTest, MultibodyMatchesTheModelsKinematics) {
  World world(empty_, physics_);
  SimRobot dut(world, model_, X_WB_, GripperConfig{}, home_);
  const KinematicChain chain = model_.Chain("base_link", "tool0");
  world.Step(10);
  const Eigen::Isometry3d expected = X_WB_ * RobotModel::ForwardKinematics(chain, dut.JointPositions());
  const Eigen::Isometry3d actual = dut.LinkPose("tool0");
  EXPECT_LT((expected.translation() - actual.translation()).norm(), 1e-5);
  EXPECT_LT(Eigen::AngleAxisd(expected.linear().transpose() * actual.linear()).angle(), 1e-4);
}

TEST_F(SimRobotTest, TracksATwoSecondTrajectoryWithinTwoMillimetres) {
  World world(empty_, physics_);
  SimRobot dut(world, model_, X_WB_, GripperConfig{}, home_);
  world.Step(120);  // settle at home
  const Eigen::VectorXd vmax = Limits(&RobotJoint::velocity);
  const Eigen::VectorXd amax = vmax;  // 180 deg/s^2 (FACTS: UR5)
  Eigen::VectorXd goal = home_;
  goal << 0.5, -0.8, 0.8, -1.2, -0.9, 1.4;
  // Half the speed limits; the distance is chosen so that the move takes about 2 s.
  const JointTrajectory traj =
      JointTrajectory::Straight(dut.JointPositions(), goal, vmax, amax, 0.5, world.dt());
  ASSERT_GT(traj.duration(), 1.5);
  ASSERT_LT(traj.duration(), 3.0);
  const KinematicChain chain = model_.Chain("base_link", "tool0");
  dut.StartTrajectory(traj);
  const double t0 = world.time();
  double worst = 0.0;
  while (world.time() < t0 + traj.duration() + 0.25) {
    world.Step();
    Eigen::VectorXd q, qd;
    traj.Sample(world.time() - t0, q, qd);
    const Eigen::Isometry3d commanded = X_WB_ * RobotModel::ForwardKinematics(chain, q);
    worst = std::max(worst, (commanded.translation() - dut.LinkPose("tool0").translation()).norm());
  }
  RecordProperty("worst_tool_error_mm", std::to_string(1000.0 * worst));
  EXPECT_LT(worst, 0.002);
  // At rest the servo settles within 2 mrad (all joints together) of the goal.
  EXPECT_LT((dut.JointPositions() - goal).norm(), 2e-3);
}

// Moves the flange 0.25 m straight ahead along its own axis (at `speed` of 180 deg/s and deg/s²)
// through whatever is there, or with guard_force_n > 0 until rigid contact pushes back harder
// than that; false if it stopped.
bool PushForward(SimRobot& robot, World& world, double guard_force_n = 0.0, double speed = 0.3) {
  const Ur5Ik ik;
  Eigen::Isometry3d goal = robot.LinkPose("tool0");
  goal.translation() += 0.25 * goal.linear().col(2);
  const std::vector<Vector6d> sols =
      ik.Solve(robot.base_pose().inverse() * goal, Vector6d(robot.JointPositions()));
  EXPECT_FALSE(sols.empty());
  if (sols.empty()) return true;
  Eigen::VectorXd v = Eigen::VectorXd::Constant(6, M_PI);
  const JointTrajectory t =
      JointTrajectory::Straight(robot.JointPositions(), Eigen::VectorXd(sols[0]), v, v, speed, world.dt());
  if (guard_force_n > 0.0) return robot.ExecuteGuarded(t, guard_force_n);
  robot.Execute(t);
  return true;
}

// A 2 cm branch across the flange's way `distance` m ahead of `tool`, `aside` m off its axis
// along the tool's x (towards finger 0).
Orchard BranchAhead(const Eigen::Isometry3d& tool, double distance = 0.15, double aside = 0.0) {
  const Vector3d ahead = tool.translation() + distance * tool.linear().col(2) + aside * tool.linear().col(0);
  Orchard o;
  o.branches.push_back({ahead - 0.3 * tool.linear().col(1), ahead + 0.3 * tool.linear().col(1), 0.02, 0.02, 0});
  return o;
}

TEST_F(SimRobotTest, RecordsWoodImpulsesAndCountsLeavesSeparately) {
  const Eigen::Isometry3d tool = HomeTool();
  const Vector3d ahead = tool.translation() + 0.15 * tool.linear().col(2);
  const Vector3d across = tool.linear().col(1);
  const Orchard with_branch = BranchAhead(tool);
  Orchard with_leaf;
  Leaf leaf;
  leaf.X_WL.linear() = tool.linear();
  leaf.X_WL.translation() = ahead;
  leaf.length = leaf.width = 0.1;
  leaf.thickness = 0.001;
  with_leaf.leaves.push_back(leaf);
  {
    World world(with_branch, physics_);
    SimRobot dut(world, model_, X_WB_, GripperConfig{}, home_);
    PushForward(dut, world);
    EXPECT_GT(dut.contacts().wood_steps, 0);
    EXPECT_GT(dut.contacts().max_wood_impulse, 0.0);
    // The hardest contact: a gripper part (the tool pushes forward into the branch), on wood,
    // on the branch's surface (2 cm radius, 5 mm for contact margins).
    const RobotContacts& c = dut.contacts();
    EXPECT_TRUE(c.worst_part.rfind("finger", 0) == 0 || c.worst_part == "gripper_palm") << c.worst_part;
    EXPECT_EQ(c.worst_struck, "wood");
    EXPECT_GT(c.worst_impulse, 0.0);
    EXPECT_LE(c.worst_impulse, c.max_wood_impulse + 1e-12);
    const Vector3d d = c.worst_point - ahead;
    EXPECT_NEAR((d - d.dot(across) * across).norm(), 0.02, 0.005);
  }
  {
    World world(with_leaf, physics_);
    SimRobot dut(world, model_, X_WB_, GripperConfig{}, home_);
    PushForward(dut, world);
    EXPECT_GT(dut.contacts().leaf_steps, 0);
    EXPECT_EQ(dut.contacts().wood_steps, 0);
    // The leaf pushes nothing: the arm reaches its goal.
    Eigen::Isometry3d goal = tool;
    goal.translation() += 0.25 * tool.linear().col(2);
    EXPECT_LT((dut.LinkPose("tool0").translation() - goal.translation()).norm(), 0.003);
  }
}

// A fruit of `radius` hanging where the home pose's fingers close (its stem strong enough not
// to matter here).
Orchard FruitInTheHand(const Eigen::Isometry3d& tool, double radius) {
  Orchard o;
  Fruit f;
  f.id = 1;
  f.radius = radius;
  f.mass = 0.18;
  f.centre = tool.translation() + (0.035 + f.radius) * tool.linear().col(2);
  f.stem_anchor = f.centre + Vector3d(0, 0, f.radius + 0.02);
  f.stem_length = 0.02;
  f.pull_threshold_n = f.twist_threshold_nm = f.bend_threshold_nm = 1e4;
  o.fruits.push_back(f);
  return o;
}

TEST_F(SimRobotTest, AGuardedMoveStopsAtABranchBeforeItStrikesHard) {
  // A 2 cm branch across the flange's way 15 cm ahead. Pushed through it, the gripper strikes it
  // with more than 0.5 N s in a step (the harvest's damage level); guarded at 30 N it stops at
  // the first touch and holds there.
  const Eigen::Isometry3d tool = HomeTool();
  const Orchard o = BranchAhead(tool);
  {
    World world(o, physics_);
    SimRobot dut(world, model_, X_WB_, GripperConfig{}, home_);
    EXPECT_TRUE(PushForward(dut, world));
    EXPECT_GT(dut.contacts().max_wood_impulse, 0.5);
  }
  World world(o, physics_);
  SimRobot dut(world, model_, X_WB_, GripperConfig{}, home_);
  EXPECT_FALSE(PushForward(dut, world, 30.0));
  EXPECT_GT(dut.contacts().wood_steps, 0);
  EXPECT_LT(dut.contacts().max_wood_impulse, 0.5);
  // Short of the branch's far side, and at rest 0.2 s later.
  const double advanced = (dut.LinkPose("tool0").translation() - tool.translation()).dot(tool.linear().col(2));
  EXPECT_GT(advanced, 0.0);
  EXPECT_LT(advanced, 0.15);
  world.Step(static_cast<int>(0.2 / world.dt()));
  EXPECT_LT(dut.JointVelocities().norm(), 0.01);
  EXPECT_LT(dut.contacts().max_wood_impulse, 0.5);
  // Without contact it runs to the end: with the branch gone, as Execute does.
  World free_world(empty_, physics_);
  SimRobot free_dut(free_world, model_, X_WB_, GripperConfig{}, home_);
  EXPECT_TRUE(PushForward(free_dut, free_world, 30.0));
  EXPECT_NEAR((free_dut.LinkPose("tool0").translation() - tool.translation()).dot(tool.linear().col(2)), 0.25, 0.003);
}

TEST_F(SimRobotTest, AGuardCannotSoftenAFingertipsFirstStrikeAtSpeed) {
  // The branch 5 cm off the axis and 20 cm ahead: finger 0's tip meets it at half the joints'
  // limits and strikes over 0.5 N s in its first steps of contact, before the stop can act
  // (0.76 N s here, 2.5 unguarded; why the harvest's approach is unguarded by default).
  World world(BranchAhead(HomeTool(), 0.2, 0.05), physics_);
  SimRobot dut(world, model_, X_WB_, GripperConfig{}, home_);
  EXPECT_FALSE(PushForward(dut, world, 30.0, 0.5));
  EXPECT_GT(dut.contacts().max_wood_impulse, 0.5);
  EXPECT_EQ(dut.contacts().worst_part.rfind("finger0", 0), 0u) << dut.contacts().worst_part;
}

// The nearest any robot part comes to fruit i's shape (negative: they overlap), among the
// points Bullet reports within its contact threshold; +inf when none is that near.
double RobotGap(World& world, int i) {
  struct Nearest : btCollisionWorld::ContactResultCallback {
    double gap = std::numeric_limits<double>::infinity();
    btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                             const btCollisionObjectWrapper*, int, int) override {
      gap = std::min(gap, static_cast<double>(cp.getDistance()));
      return 0;
    }
  } nearest;
  World::Impl& w = world.impl();
  btCollisionObject* fruit = w.fruits[static_cast<size_t>(i)].body;
  const btCollisionObjectArray& all = w.world.getCollisionObjectArray();
  for (int k = 0; k < all.size(); ++k) {
    if (all[k]->getUserIndex() == kRobot) w.world.contactPairTest(fruit, all[k], nearest);
  }
  return nearest.gap;
}

TEST_F(SimRobotTest, AHangingFruitGoesToTheSolverBeforeTheHandReachesIt) {
  // A fruit hanging free 18 cm beyond the palm; the hand moves 25 cm forward into it.
  Orchard o = FruitInTheHand(HomeTool(), 0.037);
  o.fruits[0].centre += 0.18 * HomeTool().linear().col(2);
  o.fruits[0].stem_anchor += 0.18 * HomeTool().linear().col(2);
  const StemConfig stems;  // a stem that swings and twists, as the orchard's do
  o.fruits[0].bend_limit_rad = stems.bend_limit_deg * M_PI / 180.0;
  o.fruits[0].bend_stiffness_nm_per_rad = stems.bend_stiffness_nm_per_rad;
  o.fruits[0].twist_stiffness_nm_per_rad = stems.twist_stiffness_nm_per_rad;
  World world(o, physics_);
  SimRobot dut(world, model_, X_WB_, GripperConfig{}, home_);
  world.Step(30);
  ASSERT_TRUE(world.IsPendulum(0));
  double gap_at_hand_over = -1.0, nearest_as_pendulum = 1e9, nearest = 1e9;
  world.SetStepObserver([&](double) {
    const double gap = RobotGap(world, 0);
    nearest = std::min(nearest, gap);
    if (world.IsPendulum(0)) {
      nearest_as_pendulum = std::min(nearest_as_pendulum, gap);
    } else if (gap_at_hand_over < 0.0) {
      gap_at_hand_over = gap;
    }
  });
  PushForward(dut, world);
  EXPECT_GT(gap_at_hand_over, 0.005);  // handed over with room to spare (+inf: beyond what Bullet reports)
  EXPECT_GT(nearest_as_pendulum, 0.0);  // nothing ever overlaps a pendulum
  EXPECT_LT(nearest, 0.001);            // and the hand did reach the fruit, in the solver
}

TEST_F(SimRobotTest, GripperClosesOnAFruitAndHoldsIt) {
  World world(FruitInTheHand(HomeTool(), 0.037), physics_);
  SimRobot dut(world, model_, X_WB_, GripperConfig{}, home_);
  world.Step(30);
  EXPECT_FALSE(dut.grasp_state().holding);
  dut.SetGripper(GripperCommand::kClose, 0.8);
  EXPECT_EQ(dut.grasp_state().fingers_in_contact, 3);
  EXPECT_EQ(dut.grasp_state().fruit, 0);
  EXPECT_TRUE(dut.grasp_state().holding);
  EXPECT_FALSE(dut.grasp_state().slipping);
  dut.SetGripper(GripperCommand::kOpen, 0.8);
  EXPECT_FALSE(dut.grasp_state().holding);
  EXPECT_EQ(dut.grasp_state().fingers_in_contact, 0);
}

TEST_F(SimRobotTest, AReleaseOpensWideEnoughToLetGoOfALargeFruit) {
  // At the approach width (open_angle_rad -0.2) the fingers' inner faces stand about 41 mm from
  // the axis at a 42 mm fruit's equator: it stays wedged. A release opens them to -0.35 (48 mm).
  World world(FruitInTheHand(HomeTool(), 0.042), physics_);
  SimRobot dut(world, model_, X_WB_, GripperConfig{}, home_);
  world.Step(30);
  dut.SetGripper(GripperCommand::kClose, 0.8);
  ASSERT_TRUE(dut.grasp_state().holding);
  dut.SetGripper(GripperCommand::kOpen, 0.8);
  EXPECT_FALSE(dut.grasp_state().holding);
  EXPECT_GE(dut.grasp_state().fingers_in_contact, 2);
  dut.SetGripper(GripperCommand::kClose, 0.8);
  dut.SetGripper(GripperCommand::kRelease, 0.8);
  EXPECT_EQ(dut.grasp_state().fingers_in_contact, 0);
}

}  // namespace
}  // namespace pomona
