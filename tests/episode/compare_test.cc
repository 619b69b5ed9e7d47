#include "episode/compare.h"

#include <gtest/gtest.h>

namespace pomona {
namespace {

// An episode of `n` fruit (ids 1..n) of which those in `harvested` were harvested, each in 5 s.
EpisodeResult Episode(std::uint64_t seed, int n, const std::vector<int>& harvested) {
  EpisodeResult e;
  e.seed = seed;
  for (int id = 1; id <= n; ++id) {
    FruitRecord f;
    f.id = id;
    f.outcome = FruitOutcome::kNoPath;
    for (int h : harvested) {
      if (h == id) f.outcome = FruitOutcome::kHarvested, f.cycle_time_s = 5.0;
    }
    e.fruits.push_back(f);
  }
  return e;
}

TEST(McNemarTest, ExactTwoSidedBinomial) {
  EXPECT_DOUBLE_EQ(McNemarExactP(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(McNemarExactP(3, 3), 1.0);
  EXPECT_NEAR(McNemarExactP(0, 5), 2.0 / 32.0, 1e-12);    // 2 * 0.5^5
  EXPECT_NEAR(McNemarExactP(1, 9), 22.0 / 1024.0, 1e-12);  // 2 * (1 + 10) / 2^10
  EXPECT_NEAR(McNemarExactP(9, 1), McNemarExactP(1, 9), 1e-15);
}

TEST(CompareTest, ARunAgainstItselfIsNotDistinguishable) {
  std::vector<EpisodeResult> a;
  for (int k = 0; k < 10; ++k) a.push_back(Episode(100 + k, 10, {1, 2, 3, 4, 5, 6}));
  const Comparison dut = Compare(a, a);
  EXPECT_EQ(dut.episodes, 10);
  EXPECT_EQ(dut.fruits, 100);
  EXPECT_DOUBLE_EQ(dut.diff, 0.0);
  EXPECT_EQ(dut.base_only + dut.new_only, 0);
  EXPECT_EQ(dut.verdict, Comparison::Verdict::kNotDistinguishable);
}

TEST(CompareTest, AClearlyWorseRunIsWorseAndTheOrderOfEpisodesDoesNotMatter) {
  std::vector<EpisodeResult> base, worse;
  for (int k = 0; k < 10; ++k) {
    base.push_back(Episode(100 + k, 10, {1, 2, 3, 4, 5, 6, 7, 8}));
    worse.insert(worse.begin(), Episode(100 + k, 10, {1, 2, 3}));  // reversed order
  }
  const Comparison dut = Compare(base, worse);
  EXPECT_NEAR(dut.diff, -0.5, 1e-12);
  EXPECT_EQ(dut.base_only, 50);
  EXPECT_EQ(dut.new_only, 0);
  EXPECT_LT(dut.mcnemar_p, 1e-10);
  EXPECT_LT(dut.diff_hi, 0.0);
  EXPECT_EQ(dut.verdict, Comparison::Verdict::kWorse);
  EXPECT_EQ(Compare(worse, base).verdict, Comparison::Verdict::kBetter);
  EXPECT_EQ(dut.outcomes.at("harvested"), std::make_pair(80, 30));
  EXPECT_NE(dut.Markdown("a", "b").find("**Verdict: b is worse at 95 %.**"), std::string::npos);
}

TEST(CompareTest, OneEpisodesGainIsNotEnough) {
  // All of the difference in one episode of ten: McNemar alone would call it (p = 0.002), the
  // episode bootstrap does not exclude 0.
  std::vector<EpisodeResult> base, next;
  for (int k = 0; k < 10; ++k) {
    base.push_back(Episode(100 + k, 10, {1, 2, 3}));
    next.push_back(Episode(100 + k, 10, k == 0 ? std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}
                                               : std::vector<int>{1, 2, 3}));
  }
  const Comparison dut = Compare(base, next);
  EXPECT_LT(dut.mcnemar_p, 0.05);
  EXPECT_LE(dut.diff_lo, 0.0);
  EXPECT_EQ(dut.verdict, Comparison::Verdict::kNotDistinguishable);
}

TEST(CompareTest, RefusesOtherEpisodesAndOtherOrchardsAndLeavesOutFailedEpisodes) {
  std::vector<EpisodeResult> a = {Episode(1, 5, {1}), Episode(2, 5, {1})};
  std::vector<EpisodeResult> other_seed = {Episode(1, 5, {1}), Episode(3, 5, {1})};
  try {
    Compare(a, other_seed);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("different episode seeds"), std::string::npos) << e.what();
  }
  std::vector<EpisodeResult> other_fruit = {Episode(1, 5, {1}), Episode(2, 6, {1})};
  EXPECT_THROW(Compare(a, other_fruit), std::invalid_argument);
  std::vector<EpisodeResult> crashed = a;
  crashed[1] = EpisodeResult();
  crashed[1].seed = 2;
  crashed[1].status = EpisodeStatus::kCrashed;
  const Comparison dut = Compare(a, crashed);
  EXPECT_EQ(dut.episodes, 1);
  EXPECT_EQ(dut.episodes_left_out, 1);
  EXPECT_EQ(dut.fruits, 5);
}

}  // namespace
}  // namespace pomona
