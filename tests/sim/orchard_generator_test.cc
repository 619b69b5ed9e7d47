#include "sim/orchard_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "sim/mesh_builder.h"
#include "sim/orchard_export.h"

namespace pomona {
namespace {

Scenario Load(const std::string& name) {
  return LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
}

TEST(OrchardGeneratorTest, SameSeedGivesIdenticalOrchard) {
  const Scenario s = Load("paper_fankhauser");
  const Orchard a = GenerateOrchard(s.orchard, s.seed);
  const Orchard b = GenerateOrchard(s.orchard, s.seed);
  EXPECT_EQ(OrchardToJson(a).dump(), OrchardToJson(b).dump());
}

// The orchard of a seed is the same whichever compiler built Pomona: every random draw is its own
// statement, never two arguments of one call (evaluated in an unspecified order). The figures were
// read off the GCC build; the sanitizer build (clang) runs this test too.
TEST(OrchardGeneratorTest, TheSameSeedGivesTheSameOrchardWhicheverCompilerBuiltIt) {
  const Scenario s = Load("trellis");
  const Orchard o = GenerateOrchard(s.orchard, s.seed);
  EXPECT_EQ(o.fruits.size(), 140u);
  EXPECT_EQ(o.leaves.size(), 4114u);
  ASSERT_FALSE(o.fruits.empty() || o.leaves.empty());
  const Eigen::Vector3d fruit = o.fruits.back().centre, leaf = o.leaves.back().X_WL.translation();
  const Eigen::Vector3f colour = o.leaves.back().colour;
  EXPECT_NEAR(fruit.x(), 0.95620371416805472, 1e-12);
  EXPECT_NEAR(fruit.y(), 0.013921709374508682, 1e-12);
  EXPECT_NEAR(fruit.z(), 2.3266550694954384, 1e-12);
  EXPECT_NEAR(leaf.x(), 0.75842050960163565, 1e-12);
  EXPECT_NEAR(leaf.z(), 2.7222738025187914, 1e-12);
  EXPECT_NEAR(colour.x(), 0.1708972305059433, 1e-7);
  EXPECT_NEAR(colour.y(), 0.34212428331375122, 1e-7);
  EXPECT_NEAR(colour.z(), 0.10670723766088486, 1e-7);
}

TEST(OrchardGeneratorTest, DifferentSeedsGiveDifferentOrchards) {
  const Scenario s = Load("quickstart");
  const Orchard a = GenerateOrchard(s.orchard, 1);
  const Orchard b = GenerateOrchard(s.orchard, 2);
  ASSERT_FALSE(a.fruits.empty());
  ASSERT_FALSE(b.fruits.empty());
  EXPECT_GT((a.fruits[0].centre - b.fruits[0].centre).norm(), 1e-3);
  EXPECT_NE(OrchardToJson(a).dump(), OrchardToJson(b).dump());
}

TEST(OrchardGeneratorTest, LeafDensityDoesNotMoveFruit) {
  // Each part of the generator draws from its own stream.
  Scenario s = Load("quickstart");
  const Orchard a = GenerateOrchard(s.orchard, s.seed);
  s.orchard.leaves.per_metre *= 0.5;
  const Orchard b = GenerateOrchard(s.orchard, s.seed);
  ASSERT_EQ(a.fruits.size(), b.fruits.size());
  EXPECT_LT(b.leaves.size(), a.leaves.size());
  for (size_t i = 0; i < a.fruits.size(); ++i) {
    EXPECT_EQ(a.fruits[i].centre, b.fruits[i].centre);
  }
}

class ArchitectureTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ArchitectureTest, FruitHangFreeOfWoodWiresAndEachOther) {
  const Scenario s = Load(GetParam());
  const Orchard dut = GenerateOrchard(s.orchard, s.seed);
  ASSERT_GE(dut.fruits.size(), 0.8 * dut.fruits_requested);
  const double gap = s.orchard.fruit.clearance_m - 1e-9;
  for (const Fruit& f : dut.fruits) {
    for (const auto* list : {&dut.branches, &dut.posts, &dut.wires}) {
      for (const Segment& seg : *list) ASSERT_GE(SphereCapsuleGap(f.centre, f.radius, seg), gap);
    }
    for (const Fruit& g : dut.fruits) {
      if (g.id != f.id) ASSERT_GE((f.centre - g.centre).norm() - f.radius - g.radius, gap);
    }
    // Hanging straight down from the anchor, a stem length above the fruit's top.
    EXPECT_NEAR((f.stem_anchor - f.centre).norm(), f.stem_length + f.radius, 1e-12);
    EXPECT_NEAR(f.stem_anchor.x(), f.centre.x(), 1e-12);
    EXPECT_NEAR(f.stem_anchor.y(), f.centre.y(), 1e-12);
    EXPECT_GT(f.centre.z() - f.radius, 0.3);
  }
}

TEST_P(ArchitectureTest, LeavesNeverIntersectFruit) {
  const Scenario s = Load(GetParam());
  const Orchard dut = GenerateOrchard(s.orchard, s.seed);
  ASSERT_GT(dut.leaves.size(), 100u);
  for (const Leaf& l : dut.leaves) {
    const Eigen::Vector3d half(0.5 * l.length, 0.5 * l.width, 0.5 * l.thickness);
    for (const Fruit& f : dut.fruits) {
      const Eigen::Vector3d p = l.X_WL.inverse() * f.centre;
      ASSERT_GT((p - p.cwiseMax(-half).cwiseMin(half)).norm(), f.radius);
    }
  }
}

TEST_P(ArchitectureTest, PropertiesWithinConfiguredRanges) {
  const Scenario s = Load(GetParam());
  const Orchard dut = GenerateOrchard(s.orchard, s.seed);
  const StemConfig& stem = s.orchard.stem;
  for (const Fruit& f : dut.fruits) {
    EXPECT_GE(2 * f.radius, s.orchard.fruit.diameter_m.lo);
    EXPECT_LE(2 * f.radius, s.orchard.fruit.diameter_m.hi);
    EXPECT_GT(f.mass, 0.09);  // 60 - 90 mm apples weigh about 130 - 300 g (FACTS)
    EXPECT_LT(f.mass, 0.35);
    EXPECT_GE(f.pull_threshold_n, stem.pull_threshold_n.lo);
    EXPECT_LE(f.pull_threshold_n, stem.pull_threshold_n.hi);
    EXPECT_GE(f.twist_threshold_nm, stem.twist_threshold_nm.lo);
    EXPECT_LE(f.twist_threshold_nm, stem.twist_threshold_nm.hi);
    EXPECT_GE(f.stem_length, stem.length_m.lo);
    EXPECT_LE(f.stem_length, stem.length_m.hi);
  }
  for (const Tree& t : dut.trees) {
    EXPECT_GE(t.height, s.orchard.tree.height_m.lo);
    EXPECT_LE(t.height, s.orchard.tree.height_m.hi);
  }
  // Laterals stay inside the canopy depth (small slack for the random bends).
  for (const Segment& b : dut.branches) {
    const double lean = dut.architecture == "v_trellis" ? b.p1.z() * std::tan(0.3) : 0.0;
    EXPECT_LE(std::abs(b.p1.y()), 0.5 * s.orchard.canopy_depth_m + lean + 0.05);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ArchitectureTest,
                         ::testing::Values("quickstart", "paper_fankhauser", "trellis",
                                           "v_trellis"));

TEST(OrchardGeneratorTest, TrellisOnlyForWalls) {
  const Scenario spindle = Load("paper_fankhauser");
  EXPECT_TRUE(GenerateOrchard(spindle.orchard, 1).posts.empty());
  const Scenario wall = Load("trellis");
  const Orchard planar = GenerateOrchard(wall.orchard, 1);
  EXPECT_GE(planar.posts.size(), 2u);
  EXPECT_EQ(planar.wires.size(), wall.orchard.trellis.wire_heights_m.size());
  for (const Segment& w : planar.wires) EXPECT_NEAR(w.p0.y(), 0.0, 1e-12);
  const Scenario v = Load("v_trellis");
  const Orchard vee = GenerateOrchard(v.orchard, 1);
  EXPECT_EQ(vee.wires.size(), 2 * v.orchard.trellis.wire_heights_m.size());
}

TEST(OrchardGeneratorTest, PaperSectionHasFifteenToTwentyFiveFruitInReach) {
  const Scenario s = Load("paper_fankhauser");
  const Orchard dut = GenerateOrchard(s.orchard, s.seed);
  const int n = FruitWithinReach(dut, s);
  EXPECT_GE(n, 15);
  EXPECT_LE(n, 25);
  EXPECT_GE(s.robot.row_distance_m, 0.8);
  EXPECT_LE(s.robot.row_distance_m, 1.2);
}

double LeafAreaPerMetre(const Orchard& o, const OrchardConfig& c) {
  double area = 0.0;
  for (const Leaf& l : o.leaves) area += kLeafBladeFill * l.length * l.width;
  return area / (c.trees * c.spacing_m);
}

TEST(OrchardGeneratorTest, ALeafAreaTargetScalesTheLeaves) {
  OrchardConfig c = Load("paper_fankhauser").orchard;
  const Orchard plain = GenerateOrchard(c, 3);
  const double plain_area = LeafAreaPerMetre(plain, c);
  // paper_fankhauser's 120 leaves per metre of wood: about 1.7 m^2 per metre of row.
  EXPECT_GT(plain_area, 1.4);
  EXPECT_LT(plain_area, 2.0);
  for (double target : {3.0, 5.0}) {
    c.leaves.area_per_metre_m2 = target;
    const Orchard dense = GenerateOrchard(c, 3);
    // Within 3 % (the generator stops within 2 %; a last pass may overshoot).
    EXPECT_NEAR(LeafAreaPerMetre(dense, c), target, 0.03 * target) << target;
    // The wood and the fruit are those of the plain orchard: only the leaves follow the target.
    EXPECT_EQ(dense.branches.size(), plain.branches.size());
    EXPECT_EQ(dense.fruits.size(), plain.fruits.size());
  }
}

// Median distance from each leaf's base (the petiole end) to the nearest other leaf's base.
double MedianNearestLeafBase(const Orchard& o) {
  std::vector<Eigen::Vector3d> base;
  for (const Leaf& l : o.leaves) base.push_back(l.X_WL * Eigen::Vector3d(-0.5 * l.length, 0, 0));
  std::vector<double> nearest;
  for (size_t i = 0; i < base.size(); ++i) {
    double d = 1e9;
    for (size_t j = 0; j < base.size(); ++j) {
      if (j != i) d = std::min(d, (base[i] - base[j]).norm());
    }
    nearest.push_back(d);
  }
  std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
  return nearest[nearest.size() / 2];
}

TEST(OrchardGeneratorTest, LeafClustersKeepTheLeafAreaAndGatherTheLeaves) {
  OrchardConfig c = Load("paper_fankhauser").orchard;
  c.trees = 1;
  const Orchard single = GenerateOrchard(c, 5);
  c.leaves.cluster_leaves = 6;
  const Orchard rosettes = GenerateOrchard(c, 5);
  EXPECT_EQ(OrchardToJson(rosettes).dump(), OrchardToJson(GenerateOrchard(c, 5)).dump());
  // The same leaves per metre: the area within 10 % (a tree has some hundreds of rosettes).
  EXPECT_NEAR(LeafAreaPerMetre(rosettes, c), LeafAreaPerMetre(single, c), 0.1 * LeafAreaPerMetre(single, c));
  EXPECT_EQ(rosettes.fruits.size(), single.fruits.size());
  // Rosettes: a leaf's nearest neighbour starts within a couple of centimetres (the spread of
  // bases in a rosette, 3 - 15 mm along the blades), under half the scattered leaves' distance.
  const double scattered = MedianNearestLeafBase(single), gathered = MedianNearestLeafBase(rosettes);
  EXPECT_LT(gathered, 0.5 * scattered) << gathered << " vs " << scattered;
  EXPECT_LT(gathered, 0.02);
  for (const Leaf& l : rosettes.leaves) ASSERT_NEAR(l.X_WL.linear().determinant(), 1.0, 1e-9);
}

}  // namespace
}  // namespace pomona
