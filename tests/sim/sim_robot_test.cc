#include "sim/sim_robot.h"

#include <gtest/gtest.h>

#include "planning/urdf_loader.h"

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

TEST_F(SimRobotTest, GripperClosesAndOpens) {
  World world(empty_, physics_);
  SimRobot dut(world, model_, X_WB_, GripperConfig{}, home_);
  dut.SetGripper(true, 0.5);
  EXPECT_EQ(dut.grasp_state().fingers_in_contact, 0);
  EXPECT_FALSE(dut.grasp_state().holding);
  dut.SetGripper(false, 0.5);
}

}  // namespace
}  // namespace pomona
