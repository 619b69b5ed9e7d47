#include "perception/point_cloud.h"

#include <gtest/gtest.h>

namespace pomona {
namespace {

using Eigen::Vector3d;

TEST(PointCloudTest, BackProjectInvertsTheCameraModel) {
  RgbdFrame f;
  f.intrinsics = CameraIntrinsics::FromHorizontalFov(64, 48, 1.2);
  f.X_WC = Eigen::Translation3d(1, 2, 3) * Eigen::AngleAxisd(0.4, Vector3d::UnitY());
  f.depth = Image<float>(64, 48, 1, 0.0f);
  const Vector3d p_W(1.2, 2.1, 4.0);
  const Vector3d p_C = f.X_WC.inverse() * p_W;
  const Eigen::Vector2d uv = f.intrinsics.Project(p_C);
  // The nearest pixel centre's ray at the point's depth lands within half a pixel of it.
  const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
  f.depth.at(u, v) = static_cast<float>(p_C.z());
  const Points out = BackProject(f, {v * 64 + u, 0});  // pixel 0 has no depth: skipped
  ASSERT_EQ(out.size(), 1u);
  EXPECT_LT((out[0] - p_W).norm(), 0.75 * p_C.z() / f.intrinsics.fx);  // half a pixel diagonal
  EXPECT_NEAR((f.X_WC.inverse() * out[0]).z(), p_C.z(), 1e-6);
}

TEST(PointCloudTest, VoxelDownsampleKeepsOneMeanPerVoxel) {
  Points p;
  for (int i = 0; i < 10; ++i) p.emplace_back(0.001 * i, 0.0, 0.0);      // one 5 cm voxel
  for (int i = 0; i < 4; ++i) p.emplace_back(0.1 + 0.001 * i, 0.0, 0.0);  // another
  p.emplace_back(-0.01, 0.0, 0.0);                                          // a third (x < 0)
  const Points out = VoxelDownsample(p, 0.05);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_NEAR(out[0].x(), 0.0045, 1e-12);
  EXPECT_NEAR(out[1].x(), 0.1015, 1e-12);
  EXPECT_NEAR(out[2].x(), -0.01, 1e-12);
}

TEST(PointCloudTest, NeighbourhoodIsABall) {
  const Points p{{0, 0, 0}, {0.29, 0, 0}, {0.31, 0, 0}, {0.2, 0.2, 0.2}};
  const Points out = Neighbourhood(p, Vector3d::Zero(), 0.3);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].x(), 0.29);
}

}  // namespace
}  // namespace pomona
