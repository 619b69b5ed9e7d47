#include "perception/point_cloud.h"

#include <gtest/gtest.h>

#include <cmath>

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

TEST(PointCloudTest, SeenThroughWhenTheDepthAtAFruitsPlaceLiesBeyondIt) {
  // A 4 cm fruit 1 m in front of the camera, which looks along +z from the origin: 12.8 px in
  // radius (fx 320), the disc tested 6.4 px.
  RgbdFrame f;
  f.intrinsics = CameraIntrinsics::FromHorizontalFov(640, 480, M_PI / 2.0);
  const Vector3d c(0.0, 0.0, 1.0);
  auto with_depth = [&](float z) {
    f.depth = Image<float>(640, 480, 1, z);
    return SeenThrough(f, c, 0.04);
  };
  EXPECT_TRUE(with_depth(1.5f));    // the canopy behind it: the fruit is gone
  EXPECT_FALSE(with_depth(0.97f));  // its own surface
  EXPECT_FALSE(with_depth(0.5f));   // a leaf in front of it
  EXPECT_FALSE(with_depth(0.0f));   // no depth: nothing known
  // Just beyond its far side (1.05 m) counts; about 30 % of the disc hidden does not matter,
  // about 70 % does.
  const int cx = static_cast<int>(std::lround(f.intrinsics.cx));
  for (int edge : {cx - 2, cx + 2}) {
    f.depth = Image<float>(640, 480, 1, 1.05f);
    for (int v = 0; v < 480; ++v) {
      for (int u = 0; u < edge; ++u) f.depth.at(u, v) = 0.5f;
    }
    EXPECT_EQ(SeenThrough(f, c, 0.04), edge < cx) << edge;
  }
  // Out of the picture, or behind the camera: not seen through.
  f.depth = Image<float>(640, 480, 1, 1.5f);
  EXPECT_FALSE(SeenThrough(f, Vector3d(3.0, 0.0, 1.0), 0.04));
  EXPECT_FALSE(SeenThrough(f, Vector3d(0.0, 0.0, -1.0), 0.04));
}

}  // namespace
}  // namespace pomona
