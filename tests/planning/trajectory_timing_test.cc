#include "planning/trajectory_timing.h"

#include <gtest/gtest.h>

#include "common/rng.h"

namespace pomona {
namespace {

using Eigen::VectorXd;

VectorXd Limits(double v) { return VectorXd::Constant(6, v); }

std::vector<VectorXd> RandomPath(Rng& rng, int points) {
  std::vector<VectorXd> p;
  VectorXd q = VectorXd::Zero(6);
  for (int i = 0; i < points; ++i) {
    for (int k = 0; k < 6; ++k) q[k] += rng.Uniform(-0.8, 0.8);
    p.push_back(q);
  }
  return p;
}

TEST(TrajectoryTimingTest, RespectsLimitsEndsExactlyAndStaysNearThePath) {
  Rng rng(21);
  const VectorXd vmax = Limits(M_PI), amax = Limits(M_PI);  // UR5: 180 deg/s, 180 deg/s^2
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<VectorXd> path = RandomPath(rng, 2 + trial % 5);
    const JointTrajectory dut = TimeOptimalTrajectory(path, vmax, amax);
    ASSERT_GE(dut.times.size(), 2u);
    EXPECT_EQ(dut.positions.front(), path.front());
    EXPECT_EQ(dut.positions.back(), path.back());
    EXPECT_EQ(dut.velocities.front().norm(), 0.0);
    EXPECT_EQ(dut.velocities.back().norm(), 0.0);
    for (size_t i = 1; i < dut.times.size(); ++i) {
      const double dt = dut.times[i] - dut.times[i - 1];
      ASSERT_GT(dt, 0.0);
      EXPECT_LE(dut.velocities[i].cwiseAbs().maxCoeff(), M_PI * (1 + 1e-6)) << "trial " << trial;
      // Accelerations from the sampled velocities (the grid makes them exact to a few percent).
      const VectorXd acc = (dut.velocities[i] - dut.velocities[i - 1]) / dt;
      EXPECT_LE(acc.cwiseAbs().maxCoeff(), M_PI * 1.05) << "trial " << trial << " sample " << i;
      // Consistent: positions follow the velocities.
      const VectorXd mid = 0.5 * (dut.velocities[i] + dut.velocities[i - 1]) * dt;
      EXPECT_LT((dut.positions[i] - dut.positions[i - 1] - mid).cwiseAbs().maxCoeff(), 2e-3);
    }
    // Inner waypoints are passed within the blend tolerance (0.05 rad).
    for (size_t w = 1; w + 1 < path.size(); ++w) {
      double best = 1e9;
      for (const VectorXd& q : dut.positions) best = std::min(best, (q - path[w]).norm());
      EXPECT_LT(best, 0.05 + 0.01) << "trial " << trial << " waypoint " << w;
    }
  }
}

TEST(TrajectoryTimingTest, AtLeastAsFastAsTrapezoidalProfiles) {
  Rng rng(5);
  const VectorXd vmax = Limits(M_PI), amax = Limits(M_PI);
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<VectorXd> path = RandomPath(rng, 4);
    double trapezoid = 0.0;  // stopping at every waypoint, each segment at the limits
    for (size_t i = 1; i < path.size(); ++i) {
      trapezoid += JointTrajectory::Straight(path[i - 1], path[i], vmax, amax, 1.0, 1.0 / 240).duration();
    }
    const double dut = TimeOptimalTrajectory(path, vmax, amax).duration();
    EXPECT_LE(dut, trapezoid * 1.001) << "trial " << trial;
  }
  // On a single straight segment both are the same bang-bang (or trapezoid) profile.
  const std::vector<VectorXd> line = {VectorXd::Zero(6), VectorXd::Constant(6, 1.0)};
  const double trapezoid = JointTrajectory::Straight(line[0], line[1], vmax, amax, 1.0, 1e-3).duration();
  EXPECT_NEAR(TimeOptimalTrajectory(line, vmax, amax).duration(), trapezoid, 0.01 * trapezoid);
}

TEST(TrajectoryTimingTest, BadInputThrows) {
  EXPECT_THROW(TimeOptimalTrajectory({}, Limits(1), Limits(1)), std::invalid_argument);
  EXPECT_THROW(TimeOptimalTrajectory({VectorXd::Zero(6)}, Limits(1), Limits(0)), std::invalid_argument);
  EXPECT_THROW(TimeOptimalTrajectory({VectorXd::Zero(3)}, Limits(1), Limits(1)), std::invalid_argument);
  const JointTrajectory still = TimeOptimalTrajectory({VectorXd::Zero(6), VectorXd::Zero(6)}, Limits(1), Limits(1));
  EXPECT_EQ(still.times.size(), 1u);
}

}  // namespace
}  // namespace pomona
