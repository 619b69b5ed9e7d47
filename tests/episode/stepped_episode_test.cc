#include "episode/stepped_episode.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "sim/renderer.h"

namespace pomona {
namespace {

Scenario Small() {
  Scenario s = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/quickstart.yaml");
  s.perception.kind = PerceptionKind::kOracle;
  s.planner.max_iterations = 20000;  // planners stop on iterations, not on the clock
  s.planner.time_limit_s = 30.0;
  s.orchard.fruit.per_tree = 10;
  return s;
}

nlohmann::json WithoutWallTimes(const EpisodeResult& r) {
  nlohmann::json j = r.ToJson();
  j.erase("wall_time_s");
  j.erase("wall_stage_s");
  for (nlohmann::json& a : j["attempts"]) a.erase("plan_wall_time_s");
  return j;
}

// Steps an episode to its end with `policy`'s orders; returns the number of decisions.
template <typename Policy>
int StepToEnd(SteppedEpisode& e, Policy policy) {
  int decisions = 0;
  while (!e.done()) {
    const PickDecision& d = e.decision();
    EXPECT_FALSE(d.open.empty());
    EXPECT_LT(d.suggested, d.open.size());
    for (size_t k = 1; k < d.open.size(); ++k) EXPECT_LT(d.open[k - 1].track, d.open[k].track);
    e.Act(policy(d));
    ++decisions;
  }
  return decisions;
}

PickOrder Suggested(const PickDecision& d) { return PickOrder{d.open[d.suggested].track, {0.0, 0.0}}; }

// The harvest loop's own choices, taken one decision at a time, are the episode RunEpisode runs.
TEST(SteppedEpisodeTest, TheLoopsOwnChoicesGiveRunEpisodesEpisode) {
  const Scenario s = Small();
  std::unique_ptr<Renderer> renderer;
  const EpisodeResult alone = RunEpisode(s, 1, renderer);
  SteppedEpisode e(s);
  e.Reset(s.seed, 1);
  ASSERT_FALSE(e.done());
  ASSERT_NE(e.decision().base, nullptr);  // global-to-local: the scan's base frame
  EXPECT_EQ(e.decision().base->camera, "base");
  EXPECT_EQ(e.decision().in_bin, 0);
  const int decisions = StepToEnd(e, Suggested);
  EXPECT_EQ(WithoutWallTimes(e.result()).dump(), WithoutWallTimes(alone).dump());
  // One attempt per decision (a pick, or a target its close view found gone).
  EXPECT_EQ(decisions, static_cast<int>(alone.attempts.size()));
  EXPECT_EQ(e.decision().attempts->size(), alone.attempts.size());
  EXPECT_TRUE(e.decision().open.empty());
  int judged_in_bin = 0;
  for (const FruitRecord& f : alone.fruits) judged_in_bin += f.in_bin;
  EXPECT_GE(e.decision().in_bin, judged_in_bin);  // the tallies count the whole section
  EXPECT_GT(judged_in_bin, 0);
}

// Other choices give another episode, the same one each time; turning the approach by the
// offset changes what the picks do.
TEST(SteppedEpisodeTest, OtherChoicesAreFollowedAndRepeatable) {
  const Scenario s = Small();
  SteppedEpisode e(s);
  auto last_turned = [](const PickDecision& d) { return PickOrder{d.open.back().track, {0.3, -0.2}}; };
  e.Reset(s.seed, 0);
  std::vector<int> order;
  const int n = StepToEnd(e, [&](const PickDecision& d) {
    order.push_back(d.open.back().track);
    return last_turned(d);
  });
  ASSERT_GT(n, 2);
  const nlohmann::json first = WithoutWallTimes(e.result());
  e.Reset(s.seed, 0);
  StepToEnd(e, last_turned);
  EXPECT_EQ(WithoutWallTimes(e.result()).dump(), first.dump());
  e.Reset(s.seed, 0);
  StepToEnd(e, Suggested);
  EXPECT_NE(WithoutWallTimes(e.result()).dump(), first.dump());
}

TEST(SteppedEpisodeTest, BadOrdersAreRefusedAndAResetAbandonsTheEpisodeUnderWay) {
  const Scenario s = Small();
  SteppedEpisode e(s);
  EXPECT_THROW(e.Act(PickOrder{1, {0.0, 0.0}}), std::logic_error);  // nothing started
  e.Reset(s.seed, 2);
  ASSERT_FALSE(e.done());
  const int pending = e.decision().open.front().track;
  EXPECT_THROW(e.Act(PickOrder{9999, {0.0, 0.0}}), std::invalid_argument);
  EXPECT_EQ(e.decision().open.front().track, pending);  // still the same decision
  e.Act(Suggested(e.decision()));
  e.Reset(s.seed, 2);  // abandons episode 2 after one pick, and starts it again
  StepToEnd(e, Suggested);
  EXPECT_THROW(e.Act(PickOrder{pending, {0.0, 0.0}}), std::logic_error);  // ended
  std::unique_ptr<Renderer> renderer;
  EXPECT_EQ(WithoutWallTimes(e.result()).dump(), WithoutWallTimes(RunEpisode(s, 2, renderer)).dump());
}

}  // namespace
}  // namespace pomona
