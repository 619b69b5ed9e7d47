#include "episode/batch.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace pomona {
namespace {

namespace fs = std::filesystem;

TEST(ShardTest, ShardsPartitionTheEpisodes) {
  EXPECT_EQ(ShardEpisodes(10, 1, 3), (std::vector<int>{0, 3, 6, 9}));
  EXPECT_EQ(ShardEpisodes(10, 3, 3), (std::vector<int>{2, 5, 8}));
  EXPECT_EQ(ShardEpisodes(2, 3, 4), std::vector<int>{});  // more shards than episodes
  std::vector<int> all;
  for (int k = 1; k <= 4; ++k) {
    for (int e : ShardEpisodes(13, k, 4)) all.push_back(e);
  }
  std::sort(all.begin(), all.end());
  for (int e = 0; e < 13; ++e) EXPECT_EQ(all.at(e), e);
  EXPECT_EQ(ParseShard("2/8"), std::make_pair(2, 8));
  for (const char* bad : {"0/4", "5/4", "2", "2/x", "2/4x", "/4"}) {
    EXPECT_THROW(ParseShard(bad), std::invalid_argument) << bad;
  }
}

// A count that is not a whole number fitting its field (too large, fractional, negative for an
// unsigned seed, a string) is named, not cast: casting such a double to int is undefined.
TEST(RunManifestTest, CountsThatAreNotWholeNumbersInRangeAreNamed) {
  const nlohmann::json good = {{"name", "q"}, {"seed", 7}, {"episodes", 2}, {"shard", 1},
                               {"shards", 1}, {"version", "v"}, {"scenario", "name: q"}};
  EXPECT_EQ(RunManifest::FromJson(good).episodes, 2);
  for (const auto& [key, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"episodes", 1.77778e117}, {"episodes", 3000000000LL}, {"shard", 1.5}, {"seed", -1}, {"shards", "2"}}) {
    nlohmann::json bad = good;
    bad[key] = value;
    try {
      RunManifest::FromJson(bad);
      ADD_FAILURE() << key << " = " << value.dump() << " was read";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + key + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(EpisodeJsonTest, AResultReadsBackAsWritten) {
  EpisodeResult r;
  r.episode = 3;
  r.seed = 18446744073709551557ull;  // needs all 64 bits
  r.status = EpisodeStatus::kTimedOut;
  r.reason = "still running";
  FruitRecord f;
  f.id = 7;
  f.outcome = FruitOutcome::kDropped;
  f.detail = "fell";
  f.reachable = true;
  f.centre_error_cm = 0.25;
  f.height_m = 1.5;
  f.hidden_fraction = 0.4;
  r.fruits = {f};
  r.attempts = nlohmann::json::array({{{"fruit", 7}}});
  r.wall_time_s = 4.0;
  r.wall_stage_s[static_cast<size_t>(Stage::kPhysics)] = 2.0;
  r.wall_stage_s[static_cast<size_t>(Stage::kPlanning)] = 1.0;
  r.wall_stage_s[static_cast<size_t>(Stage::kCollision)] = 0.5;  // within planning
  const nlohmann::json j = r.ToJson();
  EXPECT_DOUBLE_EQ(j["wall_stage_s"]["other"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["wall_stage_s"]["collision_checks"].get<double>(), 0.5);
  const EpisodeResult dut = EpisodeResult::FromJson(j);
  EXPECT_EQ(dut.ToJson(), j);
  EXPECT_EQ(dut.seed, r.seed);
  EXPECT_EQ(dut.status, EpisodeStatus::kTimedOut);
  nlohmann::json broken = j;
  broken["fruits"][0].erase("outcome");
  try {
    EpisodeResult::FromJson(broken);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "missing key 'outcome'");
  }
  nlohmann::json old = j;  // a row from before the profile: read, with none
  old.erase("wall_stage_s");
  EXPECT_EQ(EpisodeResult::FromJson(old).wall_stage_s, StageTimes{});
  broken = j;
  broken["status"] = "exploded";
  EXPECT_THROW(EpisodeResult::FromJson(broken), std::invalid_argument);
}

TEST(RunFolderTest, ReadsItsEpisodesAndNamesWhatIsWrong) {
  const fs::path dir = fs::temp_directory_path() / "pomona_run_folder_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  RunManifest m;
  m.name = "quickstart";
  m.seed = 7;
  m.episodes = 4;
  m.shard = 2;
  m.shards = 2;
  m.version = PomonaVersion();
  {
    std::ofstream(dir / "run.json") << m.ToJson().dump();
  }
  RunFolder f;
  f.manifest = m;
  for (int e : m.Episodes()) f.episodes[e].episode = e;
  f.WriteEpisodes(dir.string());
  const RunFolder dut = RunFolder::Read(dir.string());
  EXPECT_EQ(dut.episodes.size(), 2u);
  EXPECT_EQ(dut.episodes.begin()->first, 1);
  EXPECT_EQ(dut.manifest.ToJson(), m.ToJson());
  // An episode of the other shard, then one recorded twice.
  {
    std::ofstream(dir / "episodes.jsonl", std::ios::app) << f.episodes.at(1).ToJson().dump() << "\n";
  }
  try {
    RunFolder::Read(dir.string());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("episodes.jsonl line 3: episode 1 is recorded twice"), std::string::npos)
        << e.what();
  }
  {
    std::ofstream(dir / "episodes.jsonl", std::ios::app) << "{\"episode\": 2\n";
  }
  EXPECT_THROW(RunFolder::Read(dir.string()), std::invalid_argument);
  fs::remove_all(dir);
  EXPECT_THROW(RunFolder::Read(dir.string()), std::invalid_argument);
}

}  // namespace
}  // namespace pomona
