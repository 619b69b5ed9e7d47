#include "sim/coco_rle.h"

#include <gtest/gtest.h>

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

TEST(CocoRleTest, MalformedInputIsRejected) {
  EXPECT_THROW(RleFromString("1\x7f"), std::invalid_argument);
  EXPECT_THROW(RleFromString("o"), std::invalid_argument);  // continuation bit, then nothing
  EXPECT_THROW(RleDecode({1, 2}, 2, 2), std::invalid_argument);
  EXPECT_THROW(RleDecode({1, 5}, 2, 2), std::invalid_argument);
}

}  // namespace
}  // namespace pomona
