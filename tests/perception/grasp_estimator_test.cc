#include "perception/grasp_estimator.h"

#include <gtest/gtest.h>

#include "common/grasp_geometry.h"

namespace pomona {
namespace {

using Eigen::Vector3d;

// A camera at the origin looking along +y (optical z), and the points of the visible cap of a
// sphere of radius r at c, with Gaussian noise.
struct Scene {
  RgbdFrame frame;
  GraspInput input;
  Detection detection;
};

Scene MakeScene(const Vector3d& c, double r, double noise, std::uint64_t seed) {
  Scene s;
  s.frame.camera = "wrist";
  s.frame.intrinsics = CameraIntrinsics::FromHorizontalFov(640, 480, 1.2);
  s.frame.X_WC = LookAt(Vector3d::Zero(), Vector3d(0, 1, 0));
  Rng rng(seed);
  const Vector3d eye = Vector3d::Zero();
  for (int i = 0; i < 600; ++i) {
    Vector3d d(rng.Normal(), rng.Normal(), rng.Normal());
    d.normalize();
    if (d.dot(eye - c) <= 0.0) d = -d;  // the half facing the camera
    const Vector3d p = c + r * d;
    s.input.fruit_W.push_back(p + (p - eye).normalized() * rng.Normal(0.0, noise));
  }
  s.input.frame = &s.frame;
  s.input.detection = &s.detection;
  return s;
}

TEST(ClassicalGraspEstimatorTest, FitsTheSphereBehindItsVisibleCap) {
  ClassicalGraspEstimator dut;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Vector3d c(0.05, 0.5, -0.02);
    const Scene s = MakeScene(c, 0.04, 0.001, seed);
    const GraspEstimate e = dut.Estimate(s.input);
    ASSERT_TRUE(e.ok);
    EXPECT_LT((e.centre_W - c).norm(), 0.004) << seed;  // 1 mm depth noise
    EXPECT_NEAR(e.radius, 0.04, 0.004) << seed;
    EXPECT_NEAR(e.view_distance_m, c.norm(), 0.005);
    EXPECT_EQ(e.camera, "wrist");
  }
  // The same points give the same estimate.
  const Scene s = MakeScene(Vector3d(0, 0.5, 0), 0.04, 0.002, 9);
  EXPECT_EQ(dut.Estimate(s.input).centre_W, dut.Estimate(s.input).centre_W);
  // Too few points: nothing.
  Scene few = MakeScene(Vector3d(0, 0.5, 0), 0.04, 0.0, 4);
  few.input.fruit_W.resize(5);
  EXPECT_FALSE(dut.Estimate(few.input).ok);
}

TEST(ClassicalGraspEstimatorTest, ApproachesAwayFromABranchBesideTheLineOfSight) {
  ClassicalGraspEstimator dut;
  const Vector3d c(0, 0.5, 0);
  Scene s = MakeScene(c, 0.04, 0.0005, 5);
  // A branch 6 cm to the left of the fruit, parallel to the line of sight, in front of it.
  for (double y = 0.2; y <= 0.5; y += 0.005) s.input.obstacles_W.emplace_back(-0.06, y, 0.0);
  const GraspEstimate e = dut.Estimate(s.input);
  ASSERT_TRUE(e.ok);
  const Vector3d sight = (e.centre_W).normalized();
  EXPECT_LT(e.approach_W.x(), -0.05);  // the gripper (at c - a d) comes from +x, away from it
  EXPECT_LE(std::acos(e.approach_W.dot(sight)), kApproachCone + 1e-9);
  // Without the branch it comes straight along the line of sight.
  s.input.obstacles_W.clear();
  EXPECT_GT(dut.Estimate(s.input).approach_W.dot(sight), 0.9999);
}

TEST(CylinderClearanceTest, MeasuresFromTheSweptCylinderAndKeepsOnlyThePointsThatCanReachIt) {
  const Vector3d c(0, 0.5, 0), sight(0, 1, 0);
  const double r = 0.04;
  const Points points = {
      Vector3d(0.1, 0.3, 0),       // 10 cm off the axis, in front: kept
      Vector3d(0, 0.6, 0),         // behind the plane through the centre: dropped
      Vector3d(0.035, 0.47, 0.0),  // 6 mm from the fruit's surface (its rim): dropped
      Vector3d(0, 0.43, 0.052),    // 5.2 cm off the axis, in front: kept
  };
  const Points kept = CylinderObstacles(points, c, r, sight);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0], points[0]);
  EXPECT_EQ(kept[1], points[3]);
  // Along the sight line: the first point is 10 cm from the axis, less the cylinder's radius.
  EXPECT_NEAR(CylinderClearance({points[0]}, c, r, sight), 0.1 - kGripperRadius, 1e-12);
  // A point on the axis beyond the cylinder's far end (0.3 m from the centre): 5 cm from its end.
  EXPECT_NEAR(CylinderClearance({Vector3d(0, 0.15, 0)}, c, r, sight), 0.05 - kGripperRadius, 1e-12);
  // A point between the fruit and the cylinder's near end (2 cm beyond the surface) is measured
  // from that end, in the cylinder: negative.
  EXPECT_NEAR(CylinderClearance({Vector3d(0, 0.45, 0)}, c, r, sight), 0.01 - kGripperRadius, 1e-12);
  // The nearest point counts; none at all leaves it clear.
  EXPECT_NEAR(CylinderClearance(kept, c, r, sight), 0.052 - kGripperRadius, 1e-12);
  EXPECT_GT(CylinderClearance({}, c, r, sight), 1.0);
}

TEST(OracleGraspEstimatorTest, ReturnsTheTruthWithTheNoiseAsked) {
  RgbdFrame frame;
  frame.X_WC = LookAt(Vector3d::Zero(), Vector3d(0, 1, 0));
  frame.truth.push_back({7, Vector3d(0, 0.6, 0.1), 0.04, Vector3d(0, 1, 0)});
  Detection d;
  d.label = 7;
  GraspInput in;
  in.frame = &frame;
  in.detection = &d;
  OracleGraspEstimator exact(0.0, 0.0, 1);
  const GraspEstimate e = exact.Estimate(in);
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.centre_W, Vector3d(0, 0.6, 0.1));
  EXPECT_EQ(e.approach_W, Vector3d(0, 1, 0));
  d.label = 8;
  EXPECT_FALSE(exact.Estimate(in).ok);  // no truth for that instance
  d.label = 7;
  // 5 mm and 4 deg of noise: the sample deviations come out within 10 %.
  OracleGraspEstimator noisy(0.005, 4.0, 2);
  double sq = 0.0, sq_angle = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const GraspEstimate g = noisy.Estimate(in);
    sq += (g.centre_W - Vector3d(0, 0.6, 0.1)).squaredNorm() / 3.0;
    const double a = std::acos(std::clamp(g.approach_W.dot(Vector3d(0, 1, 0)), -1.0, 1.0));
    sq_angle += a * a;
  }
  EXPECT_NEAR(std::sqrt(sq / n), 0.005, 0.0005);
  EXPECT_NEAR(std::sqrt(sq_angle / n) * 180.0 / M_PI, 4.0, 0.4);
}

}  // namespace
}  // namespace pomona
