#include "perception/point_cloud.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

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

// The near half of a 4 cm sphere 0.4 m (fine spacing) or 0.8 m (coarse) from the camera, with a
// share of its points moved to random places in its box grown by 3 cm: what eval's robustness
// table does. Returns the surface points; `outliers` gets the moved ones.
Points CapWithOutliers(double spacing, double share, Points* outliers) {
  const Vector3d c(0.0, 0.0, 0.4);
  const double r = 0.04;
  Points surface;
  for (double x = -r; x <= r; x += spacing)
    for (double y = -r; y <= r; y += spacing)
      if (x * x + y * y < r * r) surface.emplace_back(x, y, c.z() - std::sqrt(r * r - x * x - y * y));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Points kept;
  for (const Vector3d& p : surface) {
    if (u(rng) < share) {
      const double z = c.z() - r - 0.03 + u(rng) * (r + 0.06);  // one draw a statement: z, y, x
      const double y = -r - 0.03 + u(rng) * (2 * r + 0.06);
      outliers->emplace_back(-r - 0.03 + u(rng) * (2 * r + 0.06), y, z);
    } else {
      kept.push_back(p);
    }
  }
  return kept;
}

TEST(PointCloudTest, WithoutSparseOutliersKeepsTheSurfaceAndDropsScatteredPoints) {
  // Raw 0.65 mm spacing (a D435 pixel at 0.4 m), 2 mm (a pixel at 1.2 m), and the 5 mm voxel
  // points the grasp net's training samples hold; 40 % outliers each time.
  for (double spacing : {0.00065, 0.002, 0.005}) {
    SCOPED_TRACE(spacing);
    Points outliers;
    const Points surface = CapWithOutliers(spacing, 0.4, &outliers);
    Points all = surface;
    all.insert(all.end(), outliers.begin(), outliers.end());
    const Points out = WithoutSparseOutliers(all);
    auto on_surface = [](const Vector3d& p) { return std::abs((p - Vector3d(0, 0, 0.4)).norm() - 0.04) < 1e-9; };
    const auto surface_kept = std::count_if(out.begin(), out.end(), on_surface);
    const auto outliers_kept = static_cast<long>(out.size()) - surface_kept;
    const auto far_kept = std::count_if(out.begin(), out.end(), [](const Vector3d& p) {
      return std::abs((p - Vector3d(0, 0, 0.4)).norm() - 0.04) > 0.012;
    });
    EXPECT_GE(surface_kept, 0.97 * surface.size());  // the rim loses a few, no more
    // Outliers survive only within a cell or two of the surface (a shell of ~10 % of the box).
    EXPECT_LE(outliers_kept, 0.15 * outliers.size()) << outliers_kept << " of " << outliers.size();
    EXPECT_LE(far_kept, 0.01 * outliers.size()) << far_kept << " of " << outliers.size();
    // In the 5 mm voxel resampling the grasp net takes, scattered outliers fill far more voxels
    // than their share of the points (each its own: 83 % of the voxels at raw density), unless
    // filtered out first (17 %, those within a cell of the surface).
    auto off_surface_share = [](const Points& p) {
      const Points v = VoxelDownsample(p, 0.005);
      return std::count_if(v.begin(), v.end(), [](const Vector3d& q) {
               return std::abs((q - Vector3d(0, 0, 0.4)).norm() - 0.04) > 0.005;
             }) / static_cast<double>(v.size());
    };
    const double before = off_surface_share(all), after = off_surface_share(out);
    EXPECT_GT(before, 0.3) << before;
    EXPECT_LT(after, std::min(0.2, 0.25 * before)) << after << " before " << before;
  }
  // Order kept, and a clean surface loses (almost) nothing.
  Points none;
  const Points clean = CapWithOutliers(0.002, 0.0, &none);
  const Points out = WithoutSparseOutliers(clean);
  EXPECT_GE(out.size(), 0.98 * clean.size());
  EXPECT_TRUE(std::is_sorted(out.begin(), out.end(), [&](const Vector3d& a, const Vector3d& b) {
    return std::find(clean.begin(), clean.end(), a) < std::find(clean.begin(), clean.end(), b);
  }));
  EXPECT_TRUE(WithoutSparseOutliers({}).empty());
  EXPECT_TRUE(WithoutSparseOutliers({Vector3d(0, 0, 1)}).empty());  // a lone point is an outlier
}

TEST(PointCloudTest, NeighbourhoodIsABall) {
  const Points p{{0, 0, 0}, {0.29, 0, 0}, {0.31, 0, 0}, {0.2, 0.2, 0.2}};
  const Points out = Neighbourhood(p, Vector3d::Zero(), 0.3);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].x(), 0.29);
}

TEST(PointCloudTest, DepthConsistentKeepsSurfacesAndDropsFlyingPixels) {
  RgbdFrame f;
  f.intrinsics = CameraIntrinsics::FromHorizontalFov(20, 10, 1.2);
  f.depth = Image<float>(20, 10, 1, 3.0f);  // a wall 3 m away
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 8; ++x) f.depth.at(x, y) = 1.0f + 0.002f * x;  // a slanted board in front, x < 8
  }
  for (int y = 0; y < 10; ++y) f.depth.at(14, y) = 0.8f;  // a twig one pixel wide
  f.depth.at(8, 4) = 2.0f;   // a flying pixel between board and wall
  f.depth.at(8, 5) = 1.6f;   // and another beside it, at a depth of its own
  f.depth.at(3, 3) = 0.0f;   // a hole in the board
  std::vector<int> all;
  for (int i = 0; i < 200; ++i) all.push_back(i);
  const std::vector<int> kept = DepthConsistent(f, all);  // 2 of 8 neighbours within 2 %
  auto has = [&](int x, int y) { return std::count(kept.begin(), kept.end(), y * 20 + x) == 1; };
  EXPECT_TRUE(has(0, 0));   // the board's corner: 3 neighbours, all on the board
  EXPECT_TRUE(has(7, 4));   // its edge
  EXPECT_TRUE(has(14, 5));   // the twig: a neighbour above and below
  EXPECT_FALSE(has(14, 0));  // its ends: one neighbour along it
  EXPECT_TRUE(has(10, 5));  // the wall
  EXPECT_TRUE(has(9, 4));   // the wall beside the flying pixels (4 wall neighbours left)
  EXPECT_FALSE(has(8, 4));
  EXPECT_FALSE(has(8, 5));
  EXPECT_FALSE(has(3, 3));  // no depth
  EXPECT_EQ(kept.size(), 195u);  // 199 with depth, less 2 flying pixels and the twig's 2 ends
  // Asking for more agreeing neighbours drops the twig (2 at most) and the corners (3).
  const std::vector<int> strict = DepthConsistent(f, all, 4);
  EXPECT_EQ(std::count(strict.begin(), strict.end(), 5 * 20 + 14), 0);
  EXPECT_EQ(std::count(strict.begin(), strict.end(), 0), 0);
  EXPECT_EQ(std::count(strict.begin(), strict.end(), 5 * 20 + 10), 1);
  // Only the pixels asked about are judged, against the neighbours asked about: of the wall's
  // pixels (x >= 8) the one beside the board that has the board's depth agrees with the board
  // only, which is not asked about.
  std::vector<int> wall;
  for (int y = 0; y < 10; ++y) {
    for (int x = 8; x < 20; ++x) wall.push_back(y * 20 + x);
  }
  f.depth.at(8, 7) = f.depth.at(7, 7);
  const std::vector<int> of_wall = DepthConsistent(f, wall);
  EXPECT_EQ(std::count(of_wall.begin(), of_wall.end(), 7 * 20 + 8), 0);
  EXPECT_EQ(std::count(of_wall.begin(), of_wall.end(), 6 * 20 + 8), 1);
  const std::vector<int> of_all = DepthConsistent(f, all);  // with the board's pixels asked about too
  EXPECT_EQ(std::count(of_all.begin(), of_all.end(), 7 * 20 + 8), 1);
}

TEST(PointCloudTest, OutsideSpheresDropsPointsOnOrNearAnySphere) {
  const Points p{{0, 0, 0}, {0.045, 0, 0}, {0.055, 0, 0}, {0.3, 0, 0}, {0.3, 0.051, 0}, {1, 1, 1}};
  const Points out = OutsideSpheres(p, {{0, 0, 0}, {0.3, 0, 0}}, {0.04, 0.04}, 0.01);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0], p[2]);
  EXPECT_EQ(out[1], p[4]);
  EXPECT_EQ(out[2], p[5]);
  EXPECT_EQ(OutsideSpheres(p, {}, {}, 0.01).size(), p.size());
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
