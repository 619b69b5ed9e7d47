#pragma once

// Batches of episodes: a run folder, its shards, and the worker processes that run its episodes.
//
// A run folder holds
//   run.json        the manifest (RunManifest): the scenario as run, its seed, how many episodes
//                   the whole run has, which shard of it this folder is, and the Pomona version;
//   scenario.yaml   the scenario as run, to replay an episode from (not read back);
//   episodes.jsonl  one EpisodeResult per line, by episode index, each written when it ended;
//   report.json     the report, once every episode of the shard is recorded.
// Every file is written atomically, so a run stopped at any moment (Ctrl-C, kill -9, power loss
// between episodes) keeps every episode that ended and resumes from there.
//
// Each episode runs in a worker process of its own (WorkerPool): one that crashes, aborts or
// hangs costs that episode alone, which is recorded with a reason (EpisodeStatus) while the
// others go on. An episode's result depends only on the scenario, its seed and the episode's
// index, never on how many workers ran or in which order.

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <sys/types.h>

#include "common/scenario.h"
#include "episode/episode.h"

namespace pomona {

// The Pomona version and source revision this build was made from.
std::string PomonaVersion();

struct RunManifest {
  std::string scenario;       // DumpScenario of the scenario as run (seed and overrides applied)
  std::string name;           // its name
  std::uint64_t seed = 0;
  int episodes = 0;           // in the whole run, every shard together
  int shard = 1, shards = 1;  // this folder runs shard `shard` of `shards` (ShardEpisodes)
  std::string version;        // PomonaVersion()
  std::string record;         // the --record folder (absolute), "" when none

  static RunManifest For(const Scenario& s, int shard = 1, int shards = 1);
  nlohmann::json ToJson() const;
  // Throws std::invalid_argument naming a missing or mistyped key.
  static RunManifest FromJson(const nlohmann::json& j);
  // The episode indices this shard runs.
  std::vector<int> Episodes() const;
};

// Shard `shard` (1-based) of `shards`: episodes shard - 1, shard - 1 + shards, ... below
// `episodes`. Throws std::invalid_argument unless 1 <= shard <= shards.
std::vector<int> ShardEpisodes(int episodes, int shard, int shards);

// "I/K" as a shard; throws std::invalid_argument naming the text when malformed.
std::pair<int, int> ParseShard(const std::string& text);

// A run folder's manifest and recorded episodes (by index). Throws std::invalid_argument naming
// the file and line of anything malformed, and an episode recorded twice or outside the shard.
struct RunFolder {
  RunManifest manifest;
  std::map<int, EpisodeResult> episodes;

  static RunFolder Read(const std::string& dir);
  // Writes run.json and scenario.yaml (atomically) from `manifest`.
  void WriteManifest(const std::string& dir) const;
  // Writes episodes.jsonl (atomically) from `episodes`.
  void WriteEpisodes(const std::string& dir) const;
  std::vector<EpisodeResult> Results() const;  // in index order
};

// Starts argv (argv[0] a path) in a process group of its own, its stdout and stderr into `log`;
// throws std::runtime_error when it cannot.
pid_t SpawnWorker(const std::vector<std::string>& argv, const std::string& log);

// Runs episodes in up to `jobs` worker processes at once. Worker(index, result_path) gives the
// command line of the process that runs episode `index` and writes its EpisodeResult JSON to
// result_path (atomically) before exiting 0.
class WorkerPool {
 public:
  struct Options {
    int jobs = 1;
    double episode_timeout_s = 0.0;  // > 0: a worker running longer is killed (kTimedOut)
    std::string scratch_dir;         // where the workers' result files go (created)
    std::function<std::vector<std::string>(int index, const std::string& result_path)> worker;
    // Each episode as it ends (in the order they end), ok or not. Failed ones carry the index,
    // seed (EpisodeSeed of `seed`), status and reason.
    std::function<void(const EpisodeResult&)> done;
    std::uint64_t seed = 0;
    // Polled while waiting: true stops every worker and returns (the episodes under way are
    // not recorded).
    std::function<bool()> stop;
  };
  // Runs `indices`; returns false when stopped before all had ended. Throws std::runtime_error
  // when a worker cannot be started.
  static bool Run(const std::vector<int>& indices, const Options& options);
};

}  // namespace pomona
