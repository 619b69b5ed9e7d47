#include "episode/episode.h"

#include <gtest/gtest.h>

#include <map>

#include "sim/renderer.h"

namespace pomona {
namespace {

// One seeded quickstart episode end to end: oracle perception, global-to-local.
TEST(HarvestEpisodeTest, AShortEpisodeIsConsistentWithTheWorld) {
  Scenario s = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/quickstart.yaml");
  s.perception.kind = PerceptionKind::kOracle;
  s.strategy.kind = StrategyKind::kGlobalToLocal;
  s.planner.max_iterations = 20000;  // planners stop on iterations, not on the clock
  s.planner.time_limit_s = 30.0;
  std::unique_ptr<Renderer> renderer;
  const EpisodeResult r = RunEpisode(s, 0, renderer);
  ASSERT_GE(r.fruits.size(), 5u);  // 10 of the 24 fruit hang within reach
  std::map<std::string, int> outcomes;
  int harvested = 0;
  for (const FruitRecord& f : r.fruits) {
    ++outcomes[ToString(f.outcome)];
    if (f.outcome == FruitOutcome::kHarvested) {
      ++harvested;
      EXPECT_TRUE(f.in_bin) << f.id;  // what the report says is where the world has it
      EXPECT_TRUE(f.detected) << f.id;
      EXPECT_GT(f.cycle_time_s, 0.0);
      EXPECT_LT(f.centre_error_cm, 1.0);  // oracle: the true centre at the time of the view
    }
    if (!f.detected) {
      EXPECT_EQ(f.outcome, FruitOutcome::kNotDetected);
    }
  }
  int total = 0;
  for (const auto& [name, n] : outcomes) total += n;
  EXPECT_EQ(total, static_cast<int>(r.fruits.size()));
  EXPECT_GE(harvested, 3) << "measured 6 of 10";
  EXPECT_GT(r.sim_time_s, 5.0);
  EXPECT_FALSE(r.attempts.empty());
  // The profile: every stage it ran took time, and the stages (collision checks lie within
  // planning and the picks) add up to no more than the episode's wall time.
  double stages = 0.0;
  for (Stage st : {Stage::kPhysics, Stage::kRendering, Stage::kNoise, Stage::kPerception, Stage::kMap, Stage::kPlanning}) {
    EXPECT_GT(r.wall_stage_s[static_cast<size_t>(st)], 0.0) << ToString(st);
    stages += r.wall_stage_s[static_cast<size_t>(st)];
  }
  EXPECT_GT(r.wall_stage_s[static_cast<size_t>(Stage::kCollision)], 0.0);
  EXPECT_LE(stages, r.wall_time_s);
  EXPECT_GT(stages, 0.5 * r.wall_time_s);  // measured 83 % of it
}

// Episode 1 after episode 0 is episode 1 alone, to the planners' paths and the simulated times:
// a run's k-th episode can be reproduced on its own with --seed EpisodeSeed(seed, k).
TEST(HarvestEpisodeTest, AnEpisodeGivesWhatItGivesAloneWhateverRanBefore) {
  Scenario s = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/quickstart.yaml");
  s.perception.kind = PerceptionKind::kOracle;
  s.planner.max_iterations = 20000;
  s.planner.time_limit_s = 30.0;
  s.orchard.fruit.per_tree = 10;  // a few picks are enough
  auto run = [&](int index) {
    static std::unique_ptr<Renderer> renderer;
    nlohmann::json j = RunEpisode(s, index, renderer).ToJson();
    j.erase("wall_time_s");  // wall-clock times differ from run to run
    j.erase("wall_stage_s");
    for (nlohmann::json& a : j["attempts"]) a.erase("plan_wall_time_s");
    return j;
  };
  const nlohmann::json alone = run(1);
  run(0);
  const nlohmann::json after = run(1);
  ASSERT_FALSE(alone["attempts"].empty());
  EXPECT_EQ(alone.dump(), after.dump());
}

TEST(HarvestEpisodeTest, EpisodesGetTheirOwnOrchards) {
  EXPECT_EQ(EpisodeSeed(7, 0), 7u);
  EXPECT_NE(EpisodeSeed(7, 1), EpisodeSeed(7, 2));
  EXPECT_EQ(EpisodeSeed(7, 3), EpisodeSeed(7, 3));
}

}  // namespace
}  // namespace pomona
