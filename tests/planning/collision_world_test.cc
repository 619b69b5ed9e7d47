#include "planning/collision_world.h"

#include <gtest/gtest.h>

#include <thread>

#include "common/rng.h"
#include "planning/urdf_loader.h"
#include "tests/planning/test_poses.h"

namespace pomona {
namespace {

using Eigen::Vector3d;


// A square wall of points (2 cm apart) normal to `normal` through `centre`.
std::vector<Vector3d> Wall(const Vector3d& centre, const Vector3d& normal, double half) {
  const Vector3d u = normal.unitOrthogonal(), v = normal.cross(u).normalized();
  std::vector<Vector3d> pts;
  for (double a = -half; a <= half; a += 0.02) {
    for (double b = -half; b <= half; b += 0.02) pts.push_back(centre + a * u + b * v);
  }
  return pts;
}

class CollisionWorldTest : public ::testing::Test {
 protected:
  void SetUp() override { model_ = LoadUrdfFile(Ur5UrdfPath()); }
  Eigen::Isometry3d Tool(const Vector6d& q) const { return ik_.Forward(q); }
  RobotModel model_;
  Ur5Ik ik_;
};

TEST_F(CollisionWorldTest, SelfCollisionPairsAreComputed) {
  const CollisionWorld dut(model_);
  const auto excluded = dut.excluded_pairs();
  auto has = [&](const std::string& a, const std::string& b) {
    for (const auto& p : excluded) {
      if ((p.first == a && p.second == b) || (p.first == b && p.second == a)) return true;
    }
    return false;
  };
  EXPECT_TRUE(has("base_link", "link1"));  // joined by joint 1
  EXPECT_TRUE(has("link2", "link3"));
  EXPECT_FALSE(has("base_link", "link4"));  // far apart in most poses: checked
  EXPECT_TRUE(dut.IsValid(Home()));
  Vector6d folded = Home();
  folded[2] = 3.0;  // elbow folded onto itself: the forearm inside the upper arm's space
  folded[1] = -0.2;
  EXPECT_FALSE(dut.IsValid(folded));
  Vector6d out_of_limits = Home();
  out_of_limits[2] = 3.5;  // the elbow is limited to +-pi
  EXPECT_FALSE(dut.IsValid(out_of_limits));
}

TEST_F(CollisionWorldTest, TheArmAsCamerasSeeItHasItsJointHousingsBeyondItsCollisionShapes) {
  // The forearm's visual mesh (link3, with its elbow housing) reaches 12 cm from the link's axis,
  // its collision cylinder 3.8 cm: a point 9 cm off the axis is the arm to a camera, and outside
  // every collision shape by more than 3 cm.
  const CollisionWorld dut(model_);
  const CollisionShape& mesh = model_.link("link3").visuals[0].geometry;
  ASSERT_FALSE(mesh.mesh_bounds.isEmpty());
  EXPECT_NEAR(mesh.mesh_bounds.max().z(), 0.12, 0.005);
  EXPECT_NEAR(mesh.mesh_bounds.min().x(), -0.437, 0.005);
  const Vector6d q = Home();
  const Eigen::Isometry3d X_B3 = RobotModel::ForwardKinematics(model_.Chain("base_link", "link3"), q.head<3>());
  const std::vector<Vector3d> points = {X_B3 * Vector3d(-0.2, 0.0, 0.11),   // in the housing's box
                                        X_B3 * Vector3d(-0.2, 0.0, 0.14),   // 2 cm beyond it
                                        X_B3 * Vector3d(-0.2, 0.0, 0.17)};  // 5 cm beyond it
  EXPECT_EQ(dut.RemoveRobotPoints(q, points, 0.03).size(), 3u);  // none near a collision shape
  EXPECT_EQ(dut.OnSeenRobot(q, points, 0.03), (std::vector<bool>{true, true, false}));
  // On the collision shapes too: the point on link3's axis.
  EXPECT_EQ(dut.OnSeenRobot(q, {X_B3 * Vector3d(-0.17, 0.0, 0.0165)}, 0.0), std::vector<bool>{true});
}

TEST_F(CollisionWorldTest, ALargePaddingKeepsObstaclesFartherButNotTheArmFromItself) {
  // At 1.5 cm of padding the shoulder met the base in every configuration: the padding is for
  // obstacles; the robot's own parts keep at most 1 cm.
  const CollisionWorld padded(model_, 0.05), plain(model_, 0.01);
  EXPECT_EQ(padded.excluded_pairs(), plain.excluded_pairs());
  Rng rng(7, "padding");
  int valid_plain = 0, valid_padded = 0;
  for (int n = 0; n < 200; ++n) {
    Vector6d q;
    for (int k = 0; k < 6; ++k) q[k] = rng.Uniform(-M_PI, M_PI);
    valid_plain += plain.IsValid(q);
    valid_padded += padded.IsValid(q);
    if (padded.IsValid(q)) EXPECT_TRUE(plain.IsValid(q));
  }
  EXPECT_EQ(valid_padded, valid_plain);  // no obstacles: the same configurations are free
  EXPECT_GT(valid_plain, 50);
  // An obstacle 3 cm from the flange's side: clear of the plain arm, not of the padded one.
  const Vector6d q = Home();
  const Eigen::Isometry3d X = Tool(q);
  const std::vector<Vector3d> wall = Wall(X.translation() - 0.12 * X.linear().col(1), X.linear().col(1), 0.04);
  CollisionWorld near_plain(model_, 0.0), near_padded(model_, 0.05);
  near_plain.SetObstaclePoints(wall, 0.01);
  near_padded.SetObstaclePoints(wall, 0.01);
  EXPECT_TRUE(near_plain.IsValid(q)) << near_plain.Explain(q);
  EXPECT_FALSE(near_padded.IsValid(q));
}

TEST_F(CollisionWorldTest, ObstaclesPaddingAllowedRegionsAndAttachedFruit) {
  const Vector6d q = Home();
  const Eigen::Isometry3d X = Tool(q);
  const Vector3d z = X.linear().col(2);
  // A wall 3 cm beyond the finger tips (flange + 0.11 m).
  const std::vector<Vector3d> wall = Wall(X.translation() + z * 0.14, z, 0.2);
  CollisionWorld tight(model_, 0.0), padded(model_, 0.05);
  tight.SetObstaclePoints(wall, 0.01);
  padded.SetObstaclePoints(wall, 0.01);
  EXPECT_GT(tight.occupied_voxels(), 100u);
  EXPECT_TRUE(tight.IsValid(q));
  EXPECT_FALSE(padded.IsValid(q));  // 5 cm of padding reaches the wall
  EXPECT_GT(tight.Clearance(q), 0.005);
  EXPECT_LT(tight.Clearance(q), 0.05);

  // Pushing the tool 6 cm into the wall collides, unless that part of the wall is allowed.
  Eigen::Isometry3d pushed = X;
  pushed.translation() += 0.06 * z;
  const std::vector<Vector6d> sols = ik_.Solve(pushed, q);
  ASSERT_FALSE(sols.empty());
  EXPECT_FALSE(tight.IsValid(sols[0]));
  AllowedRegion corridor{X.translation(), X.translation() + 0.3 * z, 0.12};
  tight.SetObstaclePoints(wall, 0.01, {corridor});
  EXPECT_TRUE(tight.IsValid(sols[0]));

  // A grasped fruit ahead of the palm is checked with the robot.
  CollisionWorld holding(model_, 0.0);
  holding.SetObstaclePoints(wall, 0.01);
  holding.AttachSphere(0.04, Vector3d(0, 0, 0.11));
  EXPECT_FALSE(holding.IsValid(q));
  holding.AttachSphere(0.0, Vector3d::Zero());
  EXPECT_TRUE(holding.IsValid(q));
}

TEST_F(CollisionWorldTest, VoxelPrefilterAgreesWithExactDistances) {
  // A dense block of points (pruned into large octree leaves) and a scattered cloud.
  std::vector<Vector3d> points;
  for (double x = -0.2; x <= 0.2; x += 0.01)
    for (double y = 0.3; y <= 0.6; y += 0.01)
      for (double z = 0.0; z <= 0.4; z += 0.01) points.push_back(Vector3d(x, y, z));
  Rng rng(4);
  for (int scattered = 0; scattered < 150;) {
    const Vector3d p(rng.Uniform(-0.8, 0.8), rng.Uniform(-0.8, 0.8), rng.Uniform(-0.3, 0.9));
    if (p.head<2>().norm() < 0.3) continue;  // keep clear of the arm's base
    points.push_back(p);
    ++scattered;
  }
  CollisionWorld bare(model_, 0.01), dut(model_, 0.01);
  dut.SetObstaclePoints(points, 0.02);
  int compared = 0, colliding = 0;
  for (int n = 0; n < 1500; ++n) {
    Vector6d q;
    for (int k = 0; k < 6; ++k) q[k] = rng.Uniform(-M_PI, M_PI);
    if (!bare.IsValid(q)) continue;  // compare obstacle checks only
    const bool hit = dut.Clearance(q) <= 1e-9;
    ASSERT_EQ(dut.IsValid(q), !hit) << q.transpose();
    ++compared;
    colliding += hit;
  }
  EXPECT_GT(compared, 300);
  EXPECT_GT(colliding, 50);
  EXPECT_LT(colliding, compared);
}

TEST_F(CollisionWorldTest, ChecksFromSeveralThreadsAgree) {
  CollisionWorld dut(model_, 0.01);
  std::vector<Vector3d> points;
  Rng rng(8);
  for (int i = 0; i < 400; ++i) {
    const Vector3d p(rng.Uniform(-0.8, 0.8), rng.Uniform(0.3, 0.8), rng.Uniform(-0.2, 0.8));
    points.push_back(p);
  }
  dut.SetObstaclePoints(points, 0.02);
  std::vector<Vector6d> qs(2000);
  for (Vector6d& q : qs) {
    for (int k = 0; k < 6; ++k) q[k] = rng.Uniform(-M_PI, M_PI);
  }
  std::vector<char> expected(qs.size()), got(qs.size());
  for (size_t i = 0; i < qs.size(); ++i) expected[i] = dut.IsValid(qs[i]);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (size_t i = t; i < qs.size(); i += 4) got[i] = dut.IsValid(qs[i]);
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(got, expected);
}

TEST_F(CollisionWorldTest, KnownBoxesCollide) {
  CollisionWorld dut(model_, 0.0);
  const Eigen::Isometry3d X = Tool(Home());
  CollisionShape box;
  box.X_LS = Eigen::Isometry3d(Eigen::Translation3d(X.translation()));
  box.size = Vector3d(0.05, 0.05, 0.05);
  dut.AddShape(box);
  EXPECT_FALSE(dut.IsValid(Home()));
}

}  // namespace
}  // namespace pomona
