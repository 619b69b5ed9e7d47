#include "planning/ur5_ik.h"

#include <gtest/gtest.h>

#include "common/rng.h"
#include "planning/urdf_loader.h"

namespace pomona {
namespace {

Vector6d RandomQ(Rng& rng) {
  Vector6d q;
  for (int i = 0; i < 6; ++i) q[i] = rng.Uniform(-M_PI, M_PI);
  return q;
}

double PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double* angle) {
  *angle = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  return (a.translation() - b.translation()).norm();
}

TEST(Ur5IkTest, ForwardOfEverySolutionReproducesThePose) {
  const Ur5Ik dut;
  Rng rng(42, "ik_test");
  int poses = 0, solutions = 0, with_eight = 0;
  double worst_pos = 0, worst_rot = 0;
  for (int n = 0; n < 10000; ++n) {
    const Vector6d q_true = RandomQ(rng);
    if (std::abs(std::sin(q_true[4])) < 1e-3) continue;  // singular poses are tested below
    const Eigen::Isometry3d X = dut.Forward(q_true);
    const std::vector<Vector6d> sols = dut.Solve(X, RandomQ(rng));
    ASSERT_FALSE(sols.empty()) << "reachable pose without a solution, q = " << q_true.transpose();
    ++poses;
    solutions += static_cast<int>(sols.size());
    with_eight += sols.size() == 8;
    for (const Vector6d& q : sols) {
      double rot;
      worst_pos = std::max(worst_pos, PoseError(dut.Forward(q), X, &rot));
      worst_rot = std::max(worst_rot, rot);
    }
  }
  EXPECT_GT(poses, 9900);
  EXPECT_LT(worst_pos, 1e-9);
  EXPECT_LT(worst_rot, 1e-9);
  EXPECT_GT(with_eight, poses / 2);  // most random poses have all 8 branches
  EXPECT_GT(solutions, 6 * poses);
}

TEST(Ur5IkTest, SolutionsAreOrderedFromTheSeedAndIncludeIt) {
  const Ur5Ik dut;
  Rng rng(3);
  for (int n = 0; n < 200; ++n) {
    const Vector6d q = RandomQ(rng);
    if (std::abs(std::sin(q[4])) < 1e-3) continue;
    const std::vector<Vector6d> sols = dut.Solve(dut.Forward(q), q);
    ASSERT_FALSE(sols.empty());
    EXPECT_LT((sols[0] - q).norm(), 1e-8);  // the seed itself comes first
    for (size_t i = 1; i < sols.size(); ++i) {
      EXPECT_LE((sols[i - 1] - q).norm(), (sols[i] - q).norm() + 1e-12);
    }
  }
}

TEST(Ur5IkTest, UnreachablePosesHaveNoSolution) {
  const Ur5Ik dut;
  for (double d : {1.0, 1.5, 3.0}) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(d, 0.2, 0.3);
    EXPECT_TRUE(dut.Solve(X, Vector6d::Zero()).empty()) << d;
  }
  Eigen::Isometry3d on_axis = Eigen::Isometry3d::Identity();  // wrist centre on the base axis
  on_axis.translation() = Eigen::Vector3d(0, 0, 0.5 + 0.0823);
  EXPECT_TRUE(dut.Solve(on_axis, Vector6d::Zero()).empty());
}

TEST(Ur5IkTest, WristSingularityTakesTheSeedsQ6) {
  const Ur5Ik dut;
  Vector6d q;
  q << 0.3, -1.2, 1.4, -0.5, 0.0, 0.7;  // q5 = 0: joints 4 and 6 aligned
  const Eigen::Isometry3d X = dut.Forward(q);
  Vector6d seed = q;
  seed[5] = -0.4;
  const std::vector<Vector6d> sols = dut.Solve(X, seed);
  ASSERT_FALSE(sols.empty());
  bool has_seed_q6 = false;
  for (const Vector6d& s : sols) {
    double rot;
    EXPECT_LT(PoseError(dut.Forward(s), X, &rot), 1e-9);
    EXPECT_LT(rot, 1e-9);
    has_seed_q6 = has_seed_q6 || std::abs(s[5] - seed[5]) < 1e-12;
  }
  EXPECT_TRUE(has_seed_q6);
}

TEST(Ur5IkTest, JointLimitsAreApplied) {
  Vector6d lower = Ur5Ik::DefaultLower(), upper = Ur5Ik::DefaultUpper();
  lower[2] = 0.0;  // elbow only on one side
  const Ur5Ik dut(Ur5Dh{}, lower, upper);
  Vector6d q;
  q << 0.2, -1.0, 1.2, -1.0, 1.1, 0.3;
  const std::vector<Vector6d> sols = dut.Solve(dut.Forward(q), q);
  ASSERT_FALSE(sols.empty());
  for (const Vector6d& s : sols) {
    for (int i = 0; i < 6; ++i) {
      EXPECT_GE(s[i], lower[i]);
      EXPECT_LE(s[i], upper[i]);
    }
  }
  EXPECT_LT(sols.size(), Ur5Ik().Solve(dut.Forward(q), q).size());
}

TEST(Ur5IkTest, UrdfModelAgreesWithTheDhModel) {
  const RobotModel model = LoadUrdfFile(Ur5UrdfPath());
  const KinematicChain chain = model.Chain("base_link", "tool0");
  ASSERT_EQ(chain.dof(), 6);
  const Ur5Ik dh;
  Rng rng(7);
  for (int n = 0; n < 1000; ++n) {
    const Vector6d q = RandomQ(rng);
    double rot;
    EXPECT_LT(PoseError(RobotModel::ForwardKinematics(chain, q), dh.Forward(q), &rot), 1e-12);
    EXPECT_LT(rot, 1e-12);
  }
  // Limits and masses from the URDF (FACTS: UR5).
  EXPECT_NEAR(chain.joints[2]->upper, M_PI, 1e-9);
  EXPECT_NEAR(chain.joints[0]->velocity, M_PI, 1e-9);
  EXPECT_NEAR(model.link("link2").mass, 8.393, 1e-12);
  EXPECT_NEAR(chain.joints[4]->effort, 28.0, 1e-12);
}

}  // namespace
}  // namespace pomona
