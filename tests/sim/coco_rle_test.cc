#include "sim/coco_rle.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "common/rng.h"

namespace pomona {
namespace {

TEST(CocoRleTest, SmallKnownMask) {
  // 2 x 2 mask, rows: [0 1; 1 1]. Column-major: 0, 1 | 1, 1 -> runs 1 zero, 3 ones.
  const std::vector<std::uint8_t> mask{0, 1, 1, 1};
  const auto runs = RleRuns(mask, 2, 2);
  EXPECT_EQ(runs, (std::vector<std::uint32_t>{1, 3}));
  EXPECT_EQ(RleToString(runs), "13");
  EXPECT_EQ(RleDecode(RleFromString("13"), 2, 2), mask);
  // A mask starting with ones gets a leading zero-length run.
  EXPECT_EQ(RleRuns({1, 0, 0, 0}, 2, 2), (std::vector<std::uint32_t>{0, 1, 3}));
}

TEST(CocoRleTest, RoundTripsRandomMasksWithLongAndShortRuns) {
  Rng rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const int w = rng.UniformInt(1, 300), h = rng.UniformInt(1, 300);
    std::vector<std::uint8_t> mask(static_cast<size_t>(w) * h);
    // Blobs make long runs, noise makes short ones; differences of both signs occur.
    const double cx = rng.Uniform(0, w), cy = rng.Uniform(0, h), r = rng.Uniform(1, 120);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        mask[y * w + x] = ((x - cx) * (x - cx) + (y - cy) * (y - cy) < r * r) ^ rng.Bernoulli(0.02);
      }
    }
    const auto runs = RleRuns(mask, w, h);
    EXPECT_EQ(RleFromString(RleToString(runs)), runs);
    EXPECT_EQ(RleDecode(runs, w, h), mask);
  }
}

// RleRunsOf reads only an id's box and gives RleRuns' runs of its mask, boxes at the image's
// edges and masks touching them included.
TEST(CocoRleTest, RunsOfAnIdWithinItsBoxEqualTheWholeMasks) {
  Rng rng(13);
  for (int trial = 0; trial < 200; ++trial) {
    const int w = rng.UniformInt(1, 60), h = rng.UniformInt(1, 60);
    std::vector<std::uint16_t> labels(static_cast<size_t>(w) * h);
    for (auto& v : labels) v = static_cast<std::uint16_t>(rng.Bernoulli(0.3) ? rng.UniformInt(1, 3) : 0);
    for (std::uint16_t id = 1; id <= 3; ++id) {
      std::vector<std::uint8_t> mask(labels.size());
      int x0 = w, y0 = h, x1 = -1, y1 = -1;
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          mask[y * w + x] = labels[y * w + x] == id;
          if (mask[y * w + x]) x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
        }
      }
      if (x1 < 0) continue;
      EXPECT_EQ(RleRunsOf(labels, w, h, id, x0, y0, x1, y1), RleRuns(mask, w, h)) << trial << " id " << id;
    }
  }
}

TEST(CocoRleTest, MalformedInputIsRejected) {
  EXPECT_THROW(RleFromString("1\x7f"), std::invalid_argument);
  EXPECT_THROW(RleFromString("o"), std::invalid_argument);  // continuation bit, then nothing
  EXPECT_THROW(RleDecode({1, 2}, 2, 2), std::invalid_argument);
  EXPECT_THROW(RleDecode({1, 5}, 2, 2), std::invalid_argument);
  // Found by the coco_rle fuzz target: a negative size, a number of 13 groups (whose shifts
  // overflow), and a run past 2^32.
  EXPECT_THROW(RleDecode({}, -1, 4), std::invalid_argument);
  EXPECT_THROW(RleFromString(std::string(12, 'o') + "0"), std::invalid_argument);
  EXPECT_THROW(RleFromString("0" + std::string(6, 'o') + "7"), std::invalid_argument);
}

}  // namespace
}  // namespace pomona
