#include "planning/pick_geometry.h"

#include <gtest/gtest.h>

#include "planning/urdf_loader.h"

namespace pomona {
namespace {

using Eigen::Vector3d;

// Points every 5 mm from a to b.
std::vector<Vector3d> Line(const Vector3d& a, const Vector3d& b) {
  std::vector<Vector3d> out;
  const int n = static_cast<int>((b - a).norm() / 0.005);
  for (int k = 0; k <= n; ++k) out.push_back(a + (b - a) * k / std::max(n, 1));
  return out;
}

// A fruit 0.55 m in front of the arm, grasped from the arm's side (+y): its stem and spur may
// be touched, a branch beside the palm may not.
class PickGeometryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = LoadUrdfFile(Ur5UrdfPath());
    poses_ = PickPosesFor(c_, a_, r_, margin_);
    const std::vector<Vector6d> sols = ik_.Solve(poses_.grasp, HomeConfiguration(ik_));
    ASSERT_FALSE(sols.empty());
    q_grasp_ = sols[0];
  }
  bool GraspFree(const std::vector<Vector3d>& points) const {
    CollisionWorld world(model_, 0.01, "tool0", -0.2);
    world.SetObstaclePoints(points, 0.02, poses_.allowed);
    return world.IsValid(q_grasp_);
  }
  RobotModel model_;
  Ur5Ik ik_;
  const Vector3d c_{0.1, 0.55, 0.1};
  const Vector3d a_ = Vector3d::UnitY();
  const double r_ = 0.04, margin_ = VoxelMargin(0.02, 0.01);
  PickPoses poses_;
  Vector6d q_grasp_;
};

TEST_F(PickGeometryTest, GraspAndPreGraspLieOnTheApproachLine) {
  EXPECT_NEAR((poses_.grasp.translation() - (c_ - a_ * (r_ + kPalmToFruit))).norm(), 0.0, 1e-12);
  EXPECT_NEAR((poses_.pre_grasp.translation() - poses_.grasp.translation()).norm(), kPreGraspDistance, 1e-12);
  EXPECT_NEAR(poses_.grasp.linear().col(2).dot(a_), 1.0, 1e-12);
  // The first finger (tool x) points as far down as it can: no finger over the stem.
  EXPECT_NEAR(poses_.grasp.linear().col(0).z(), -1.0, 1e-12);
}

TEST_F(PickGeometryTest, TheStemAndSpurAreAllowedABranchBesideThePalmIsNot) {
  EXPECT_TRUE(GraspFree({}));
  // The stem straight up from the fruit and a spur across its top, 4 - 6 cm above the surface.
  std::vector<Vector3d> stem = Line(c_ + Vector3d(0, 0, r_), c_ + Vector3d(0, 0, r_ + 0.06));
  for (const Vector3d& p : Line(c_ + Vector3d(-0.02, 0, r_ + 0.05), c_ + Vector3d(0.02, 0, r_ + 0.05))) stem.push_back(p);
  EXPECT_TRUE(GraspFree(stem));
  // A twig 9 cm above the fruit centre right over the palm (which sits r + 3.5 cm in front of
  // the centre): inside the old 11 cm corridor round the fruit, an obstacle now.
  const Vector3d over_palm = c_ - a_ * (r_ + kPalmToFruit) + Vector3d(0, 0, 0.05);
  EXPECT_FALSE(GraspFree(Line(over_palm - Vector3d(0.1, 0, 0), over_palm + Vector3d(0.1, 0, 0))));
}

TEST_F(PickGeometryTest, TheFingersTurnPastATwigInTheirWay) {
  EXPECT_EQ(FingerRoll(c_, a_, r_, {}, 0.01), 0.0);
  // A twig along the approach 5 cm under the fruit's centre: in the plane of the lowest finger
  // (tool x points down), inside the allowed sphere where the planner does not look.
  const std::vector<Vector3d> twig = Line(c_ + Vector3d(0, -0.06, -0.05), c_ + Vector3d(0, 0.03, -0.05));
  const double roll = FingerRoll(c_, a_, r_, twig, 0.005);
  EXPECT_NEAR(std::abs(roll), 20.0 * M_PI / 180.0, 1e-9);  // the least turn that clears it
  // Against the twig alone (only the fruit itself allowed), the open gripper at the grasp pose
  // strikes it unturned and clears it turned.
  auto free_at = [&](double turn) {
    const PickPoses p = PickPosesFor(c_, a_, r_, margin_, kPadShell, turn);
    EXPECT_NEAR(p.grasp.linear().col(2).dot(a_), 1.0, 1e-12);
    CollisionWorld world(model_, 0.0, "tool0", -0.2);
    world.SetObstaclePoints(twig, 0.005, {{c_, c_, r_ + 0.005}});
    for (const Vector6d& q : ik_.Solve(p.grasp, HomeConfiguration(ik_))) {
      if (world.IsValid(q)) return true;
    }
    return false;
  };
  EXPECT_FALSE(free_at(0.0));
  EXPECT_TRUE(free_at(roll));
  // Wood all round the fruit's equator: no turn helps, none is made.
  std::vector<Vector3d> ring;
  for (int k = 0; k < 72; ++k) {
    const double t = k * 2.0 * M_PI / 72.0;
    ring.push_back(c_ + 0.05 * Vector3d(std::cos(t), 0.0, std::sin(t)));
  }
  EXPECT_EQ(FingerRoll(c_, a_, r_, ring, 0.005), 0.0);
}

}  // namespace
}  // namespace pomona
