#include <gtest/gtest.h>

#include "common/scenario.h"
#include "sim/memory_estimate.h"

namespace pomona {
namespace {

Scenario Quickstart() { return LoadScenario(POMONA_SOURCE_DIR "/scenarios/quickstart.yaml"); }

TEST(MemoryEstimateTest, QuickstartNeedsWhatItsEpisodeMeasured) {
  // Measured peak of one quickstart episode: 0.30 GiB (docs/benchmarks.md#memory).
  const MemoryEstimate e = EstimateEpisodeMemory(Quickstart());
  EXPECT_GT(e.total_bytes(), 0.25 * (1 << 30));
  EXPECT_LT(e.total_bytes(), 0.45 * (1 << 30));
  EXPECT_NE(e.Describe().find("475 leaves"), std::string::npos) << e.Describe();
}

TEST(MemoryEstimateTest, TheOrchardsShareGrowsWithTheRowAndTheFramesWithTheirPixels) {
  Scenario s = Quickstart();
  s.orchard.trees = 3;
  const MemoryEstimate three = EstimateEpisodeMemory(s);
  s.orchard.trees = 30;
  const MemoryEstimate thirty = EstimateEpisodeMemory(s);
  // Counted from the first three trees, so a row ten times as long holds ten times the items.
  EXPECT_NEAR(thirty.leaves / three.leaves, 10.0, 1e-9);
  EXPECT_NEAR(thirty.fruit / three.fruit, 10.0, 1e-9);
  EXPECT_NEAR(thirty.leaf_bytes / three.leaf_bytes, 10.0, 1e-9);
  // The map holds the wood within its range (2 m either side at 1 m spacing: five trees).
  EXPECT_NEAR(thirty.wood_area_m2 / three.wood_area_m2, 5.0 / 3.0, 1e-9);
  s.cameras.base.width = 1280;  // twice the pixels of the base camera: a third more in all
  const MemoryEstimate wide = EstimateEpisodeMemory(s);
  EXPECT_NEAR(wide.pixels / thirty.pixels, 1.5, 1e-9);
  EXPECT_NEAR(wide.camera_bytes / thirty.camera_bytes, 1.5, 1e-9);
  s.map.resolution = 0.5 * s.map.resolution;
  EXPECT_NEAR(EstimateEpisodeMemory(s).map_bytes / wide.map_bytes, 4.0, 1e-9);
}

TEST(MemoryEstimateTest, TheLargestScenarioTheRangesAllowIsEstimatedInSeconds) {
  Scenario s = Quickstart();
  s.orchard.trees = 200;
  s.orchard.fruit.per_tree = 1000;
  s.orchard.tree.laterals_min = s.orchard.tree.laterals_max = 200;
  s.orchard.tree.lateral_length_m = {3.0, 3.0};
  s.orchard.tree.segment_length_m = 0.02;
  s.orchard.tree.height_m = {8.0, 8.0};
  s.orchard.tree.first_lateral_height_m = 0.1;
  s.orchard.leaves.per_metre = 500;
  s.orchard.leaves.cluster_leaves = 20;
  s.cameras.base.width = s.cameras.base.height = 4096;
  s.cameras.wrist.width = s.cameras.wrist.height = 4096;
  s.map.resolution = 0.005;
  const MemoryEstimate e = EstimateEpisodeMemory(s);
  // Tens of gigabytes: millions of leaves and a hundred thousand fruit, far over any workstation.
  EXPECT_GT(e.leaves, 5e6);
  EXPECT_GT(e.fruit, 1e5);
  EXPECT_GT(e.total_bytes(), 40.0 * (1 << 30));
}

}  // namespace
}  // namespace pomona
