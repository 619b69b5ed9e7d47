#include "perception/workspace_map.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <filesystem>

namespace pomona {
namespace {

using Eigen::Vector3d;

// A 0.4 x 0.4 m wall of points 1 m in front of the origin (y = 1), 1 cm apart.
Points Wall() {
  Points p;
  for (double x = -0.2; x <= 0.2; x += 0.01) {
    for (double z = -0.2; z <= 0.2; z += 0.01) p.emplace_back(x, 1.0, z);
  }
  return p;
}

bool Near(const Points& occupied, const Vector3d& p, double d) {
  for (const Vector3d& q : occupied) {
    if ((q - p).norm() < d) return true;
  }
  return false;
}

TEST(WorkspaceMapTest, InsertsTheWallAndClearsTheRaysToIt) {
  WorkspaceMap dut(0.05, 2.0);
  dut.Insert(Wall(), Vector3d::Zero());
  const Points occupied = dut.OccupiedCentres();
  ASSERT_GT(occupied.size(), 50u);
  for (const Vector3d& p : occupied) EXPECT_NEAR(p.y(), 1.0, 0.05);  // only the wall
  EXPECT_TRUE(Near(occupied, Vector3d(0, 1, 0), 0.05));
  // A point beyond the range clears its ray but is not an obstacle.
  WorkspaceMap short_range(0.05, 0.5);
  short_range.Insert(Wall(), Vector3d::Zero());
  EXPECT_TRUE(short_range.OccupiedCentres().empty());
}

TEST(WorkspaceMapTest, ClearSphereFreesAPickedFruitsPlace) {
  WorkspaceMap dut(0.05, 2.0);
  dut.Insert(Wall(), Vector3d::Zero());
  const size_t before = dut.OccupiedCentres().size();
  dut.ClearSphere(Vector3d(0, 1, 0), 0.06);
  const Points after = dut.OccupiedCentres();
  EXPECT_LT(after.size(), before);
  EXPECT_FALSE(Near(after, Vector3d(0, 1, 0), 0.06));
  EXPECT_TRUE(Near(after, Vector3d(0.175, 1, 0.175), 0.05));  // the corner stays
}

TEST(WorkspaceMapTest, InOccupiedKeepsThePointsInOccupiedLeavesOnly) {
  WorkspaceMap dut(0.05, 2.0);
  dut.Insert(Wall(), Vector3d::Zero());
  // On the wall, in front of it (a ray cleared it), beside it (never seen), and a picked
  // fruit's place on it.
  const Points probe = {{0.01, 1.01, 0.01}, {0.0, 0.5, 0.0}, {1.0, 1.01, 0.0}, {0.16, 1.01, 0.16}};
  dut.ClearSphere(Vector3d(0.16, 1.01, 0.16), 0.03);
  const Points out = dut.InOccupied(probe);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], probe[0]);
}

TEST(WorkspaceMapTest, ObservedTellsSeenSpaceFromUnseen) {
  WorkspaceMap dut(0.05, 2.0);
  dut.Insert(Wall(), Vector3d::Zero());
  EXPECT_TRUE(dut.Observed(Vector3d(0.01, 1.01, 0.01)));  // on the wall
  EXPECT_TRUE(dut.Observed(Vector3d(0.0, 0.5, 0.0)));     // on a ray to it
  EXPECT_FALSE(dut.Observed(Vector3d(0.0, 1.5, 0.0)));    // behind it
  EXPECT_FALSE(dut.Observed(Vector3d(1.0, 1.0, 0.0)));    // beside it
}

// A twig seen end to end gives a line of 1 cm points, two to a 2 cm leaf: below min_points
// (set against speckle) but, with line_points, an obstacle; two stray points alone stay none.
TEST(WorkspaceMapTest, LinePointsMapsThinWoodButNotSpeckle) {
  Points twig;
  for (double x = -0.2; x <= 0.2; x += 0.01) twig.emplace_back(x + 0.005, 1.005, 0.005);
  const Points speckle = {{0.505, 1.005, 0.305}, {0.515, 1.005, 0.305}};
  for (const int line : {0, 6}) {
    WorkspaceMap dut(0.02, 2.0, 3, line);
    dut.Insert(twig, Vector3d::Zero());
    dut.Insert(speckle, Vector3d::Zero());
    // 20 leaves along the twig; its last one or two at each end have too few neighbours.
    const size_t occupied = dut.OccupiedCentres().size();
    EXPECT_TRUE(line ? occupied >= 16 && occupied <= 21 : occupied == 0) << occupied << ", line_points " << line;
    EXPECT_TRUE(dut.InOccupied({Vector3d(0.005, 1.005, 0.005)}).empty());  // thin: not for the estimator
    EXPECT_TRUE(dut.Observed(Vector3d(0.005, 0.5, 0.005)));  // its rays clear the space in front
    EXPECT_TRUE(dut.InOccupied(speckle).empty()) << "line_points " << line;
    EXPECT_EQ(dut.Thin(Vector3d(0.005, 1.005, 0.005)), line > 0);
    // A pick spares the thin leaves near its target (within 0.1 m of the twig's middle: 10 of
    // them), not the others.
    const size_t spared = dut.OccupiedCentres(Vector3d(0.005, 1.005, 0.005), 0.1).size();
    EXPECT_TRUE(line ? spared >= occupied - 10 && spared <= occupied - 9 : spared == 0) << spared << " of " << occupied;
    // A leaf that gets min_points of a later frame's points is no longer thin.
    dut.Insert({{0.001, 1.001, 0.001}, {0.009, 1.009, 0.009}, {0.015, 1.015, 0.015}}, Vector3d::Zero());
    EXPECT_FALSE(dut.Thin(Vector3d(0.005, 1.005, 0.005)));
    EXPECT_EQ(dut.InOccupied({Vector3d(0.005, 1.005, 0.005)}).size(), 1u);
  }
}

TEST(WorkspaceMapTest, WritesAnOctoMapFileThatReadsBack) {
  WorkspaceMap dut(0.05, 2.0);
  dut.Insert(Wall(), Vector3d::Zero());
  const std::string path = (std::filesystem::temp_directory_path() / "pomona_map_test.bt").string();
  dut.Write(path);
  octomap::OcTree back(0.1);
  ASSERT_TRUE(back.readBinary(path));
  EXPECT_DOUBLE_EQ(back.getResolution(), 0.05);
  size_t occupied = 0;
  for (auto it = back.begin_leafs(); it != back.end_leafs(); ++it) occupied += back.isNodeOccupied(*it);
  EXPECT_GT(occupied, 0u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace pomona
