#include "episode/reachability.h"

#include <gtest/gtest.h>

#include "planning/pick_geometry.h"
#include "planning/urdf_loader.h"

namespace pomona {
namespace {

using Eigen::Vector3d;

// A 4 cm fruit 0.65 m in front of the arm base, grasped from the arm's side (+y of B).
class ReachabilityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = LoadUrdfFile(Ur5UrdfPath());
    X_WB_ = Eigen::Isometry3d(Eigen::Translation3d(0.0, -1.0, 1.3));
    base_ = RobotBaseShapes(1.3, Vector3d(-0.35, -0.35, 1.45));
  }
  Reachability::Result Check(const Orchard& o) {
    Reachability r(model_, o, X_WB_, base_, 0.02, 0.01, -0.2);
    return r.Check(kFruit, Vector3d::UnitY(), kRadius, HomeConfiguration(ik_));
  }
  // A vertical leader of radius 2.5 cm beside the fruit (across the approach), its surface `gap`
  // m from the fruit's.
  static Orchard LeaderBeside(double gap) {
    Orchard o;
    const Vector3d c = Vector3d(0.0, -1.0, 1.3) + kFruit + Vector3d(kRadius + gap + 0.025, 0, 0);
    o.branches.push_back({c - Vector3d(0, 0, 0.5), c + Vector3d(0, 0, 0.5), 0.025, 0.025, 0});
    return o;
  }
  static constexpr double kRadius = 0.04;
  inline static const Vector3d kFruit{-0.15, 0.65, 0.0};  // B
  RobotModel model_;
  Ur5Ik ik_;
  Eigen::Isometry3d X_WB_;
  RobotBase base_;
};

TEST_F(ReachabilityTest, AFruitInTheOpenIsReachable) {
  const Reachability::Result r = Check(Orchard{});
  EXPECT_TRUE(r.pre_grasp);
  EXPECT_TRUE(r.grasp);
}

TEST_F(ReachabilityTest, AGraspWhoseFingersWouldEnterTheLeaderIsNot) {
  // 5 mm from the fruit the leader's near side lies inside the planner's allowed sphere (the
  // pads' shell and margin): the pre-grasp check passes. The open fingers stand about 5 cm out
  // from the axis, two of them 30 deg above the horizontal, one on the leader's side: the
  // grasp does not.
  const Reachability::Result near = Check(LeaderBeside(0.005));
  EXPECT_TRUE(near.pre_grasp);
  EXPECT_FALSE(near.grasp);
  // 4 cm from the fruit, the fingers clear it.
  const Reachability::Result far = Check(LeaderBeside(0.04));
  EXPECT_TRUE(far.pre_grasp);
  EXPECT_TRUE(far.grasp);
}

TEST_F(ReachabilityTest, WoodAcrossThePreGraspPoseMakesItUnreachable) {
  // A 3 cm branch across the approach 15 cm in front of the grasp pose: the flange's place there.
  Orchard o;
  const Vector3d flange = Vector3d(0.0, -1.0, 1.3) + kFruit - Vector3d(0, kRadius + kPalmToFruit + kPreGraspDistance, 0);
  o.branches.push_back({flange - Vector3d(0.5, 0, 0), flange + Vector3d(0.5, 0, 0), 0.03, 0.03, 0});
  const Reachability::Result r = Check(o);
  EXPECT_FALSE(r.pre_grasp);
  EXPECT_FALSE(r.grasp);
}

}  // namespace
}  // namespace pomona
