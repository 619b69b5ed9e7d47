// pomona run: seeded harvest episodes in worker processes, report.json, episodes.jsonl and a
// summary table; resumable, shardable (Slurm job arrays), each episode isolated in its worker.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>

#include "common/atomic_file.h"
#include "episode/batch.h"
#include "episode/episode.h"
#include "episode/make_perception.h"
#include "episode/report.h"
#include "perception/a3n/a3n_perception.h"
#include "sim/renderer.h"
#include "sim/world.h"
#include "tools/commands.h"
#include "tools/harvest_sbatch.h"
#include "tools/memory_check.h"
#include "tools/scenario_args.h"
#include "tools/stop_signals.h"

namespace pomona {
namespace fs = std::filesystem;

namespace {

struct Options {
  ScenarioArgs scenario;
  int episodes = 0;
  std::string out = "out/run";
  std::vector<std::string> expect;
  std::string record;
  int jobs = 0;
  double episode_timeout_s = 3600.0;
  std::string resume;
  std::string shard;
  bool slurm_script = false;
  int tasks = 4;
  // A worker: runs one episode of the run folder `worker` and writes its result.
  std::string worker;
  int worker_episode = -1;
  std::string worker_result;
  int worker_threads = 0;
  std::vector<std::string> faults;  // crash@K, hang@K, sim_error@K: for tests
};

// Episode `index` of the run in `dir`, written to `result` (atomically); a physics blow-up is the
// episode's result (kSimError), any other failure a crash of this process.
int RunWorker(const Options& o) {
  const RunFolder folder = RunFolder::Read(o.worker);
  const Scenario s = ParseScenario(folder.manifest.scenario, o.worker + "/run.json");
  const std::string mine = "@" + std::to_string(o.worker_episode);
  for (const std::string& f : o.faults) {
    if (f == "crash" + mine) std::abort();
    if (f == "hang" + mine) {
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(60));
    }
  }
  if (s.perception.kind == PerceptionKind::kA3n) a3n::TuneTorchForCpu(o.worker_threads);
  EpisodeOptions eo;
  eo.record_dir = o.record;
  eo.status = [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  std::unique_ptr<Renderer> renderer;
  EpisodeResult r;
  try {
    if (std::find(o.faults.begin(), o.faults.end(), "sim_error" + mine) != o.faults.end()) {
      throw SimError("physics blew up (injected for a test)");
    }
    r = RunEpisode(s, o.worker_episode, renderer, eo);
  } catch (const SimError& e) {
    r = EpisodeResult();
    r.episode = o.worker_episode;
    r.seed = EpisodeSeed(s.seed, o.worker_episode);
    r.status = EpisodeStatus::kSimError;
    r.reason = e.what();
  }
  WriteFileAtomic(o.worker_result, r.ToJson().dump() + "\n");
  return 0;
}

// The shard from --shard, else from a Slurm job array's environment, else 1/1.
std::pair<int, int> ShardOf(const std::string& flag) {
  if (!flag.empty()) return ParseShard(flag);
  const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
  const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
  if (!id || !count) return {1, 1};
  const char* min = std::getenv("SLURM_ARRAY_TASK_MIN");
  const int first = min ? std::atoi(min) : 0;
  return ParseShard(std::to_string(std::atoi(id) - first + 1) + "/" + count);
}

std::string Quote(const std::string& a) {
  std::string q = "'";
  for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// tools/slurm/harvest.sbatch with its settings filled in for this run: this binary, the scenario
// and output folder as absolute paths, the run's flags, and an array of `tasks` tasks.
std::string SlurmScript(const Options& o, const Scenario& s) {
  std::string text = kHarvestSbatch;
  std::string args = "--episodes " + std::to_string(s.episodes);
  if (o.scenario.seed) args += " --seed " + std::to_string(*o.scenario.seed);
  for (const std::string& set : o.scenario.sets) args += " --set " + Quote(set);
  if (o.episode_timeout_s != 3600.0) args += " --episode-timeout " + std::to_string(o.episode_timeout_s);
  const std::pair<std::string, std::string> fills[] = {
      {"#SBATCH --array=1-4", "#SBATCH --array=1-" + std::to_string(o.tasks)},
      {"POMONA=pomona", "POMONA=" + Quote(fs::read_symlink("/proc/self/exe").string())},
      {"SCENARIO=scenarios/quickstart.yaml", "SCENARIO=" + Quote(fs::absolute(o.scenario.path).string())},
      {"OUT=out/slurm", "OUT=" + Quote(fs::absolute(o.out).lexically_normal().string())},
      {"RUN_ARGS=(--episodes 8)", "RUN_ARGS=(" + args + ")"}};
  for (const auto& [from, to] : fills) {
    const size_t at = text.find(from);
    if (at == std::string::npos) throw std::logic_error("harvest.sbatch has no line '" + from + "'");
    text.replace(at, from.size(), to);
  }
  return text;
}

std::string Hms(double s) {
  const int t = static_cast<int>(s + 0.5);
  char b[32];
  std::snprintf(b, sizeof b, "%d:%02d:%02d", t / 3600, t / 60 % 60, t % 60);
  return b;
}

}  // namespace


void AddRunCommand(CLI::App& app, int& code) {
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "run", "Harvest seeded orchard sections: scan, map, plan, pick; report the success rate and why "
             "each fruit was missed. Episodes run in worker processes; a stopped run resumes");
  opts->scenario.AddTo(*sub, false);
  sub->add_option("--episodes", opts->episodes, "episodes, each a new orchard section (default: the scenario's)")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--out", opts->out,
                  "folder for run.json, episodes.jsonl and report.json (a shard I/K of several: "
                  "OUT/shard-I-of-K)")
      ->capture_default_str();
  sub->add_option("--jobs", opts->jobs, "worker processes at once (default: the cores)")->check(CLI::Range(1, 1024));
  sub->add_option("--episode-timeout", opts->episode_timeout_s,
                  "seconds of wall time after which an episode's worker is killed and the episode recorded "
                  "as timed_out (0: none)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--resume", opts->resume,
                  "finish the run in this folder: run only its episodes not yet recorded (no SCENARIO, "
                  "--seed or --set: they come from DIR/run.json)")
      ->type_name("DIR");
  sub->add_option("--shard", opts->shard,
                  "run only shard I of K (episodes I-1, I-1+K, ...); default: from SLURM_ARRAY_TASK_ID "
                  "and SLURM_ARRAY_TASK_COUNT when set")
      ->type_name("I/K");
  sub->add_flag("--slurm-script", opts->slurm_script,
                "print an sbatch script that runs this as a Slurm job array of --tasks shards and merges "
                "them into OUT/merged (tools/slurm/harvest.sbatch filled in), and exit");
  sub->add_option("--tasks", opts->tasks, "array tasks (shards) of the --slurm-script")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  sub->add_option("--expect", opts->expect,
                  "KEY>=VALUE or KEY<=VALUE on a numeric report key (e.g. success_rate>=0.8, "
                  "cycle_time_s.median<=8); exit 3 when one is missed (repeatable)");
  sub->add_option("--record", opts->record,
                  "write an overview video with the planned paths, the wrist view of each pick and "
                  "the final OctoMap (.bt) of each episode to this folder")
      ->type_name("DIR");
  // The worker side, started by the run itself; hidden from --help.
  sub->add_option("--worker", opts->worker)->group("");
  sub->add_option("--worker-episode", opts->worker_episode)->group("");
  sub->add_option("--worker-result", opts->worker_result)->group("");
  sub->add_option("--worker-threads", opts->worker_threads)->group("");
  sub->add_option("--inject-fault", opts->faults,
                  "for tests: make episode K's worker crash (crash@K), hang (hang@K) or report a "
                  "physics blow-up (sim_error@K)")
      ->type_name("KIND@K");
  sub->callback([opts, &code] {
    const Options& o = *opts;
    if (!o.worker.empty()) {
      code = RunWorker(o);
      return;
    }
    Scenario s;
    RunFolder folder;
    std::string out = o.out;
    if (!o.resume.empty()) {
      if (!o.scenario.path.empty() || o.scenario.seed || !o.scenario.sets.empty() || o.episodes > 0 ||
          !o.shard.empty() || !o.record.empty()) {
        throw std::invalid_argument("--resume " + o.resume +
                                    " takes the scenario, seed, episodes, shard and --record folder from its "
                                    "run.json: give no SCENARIO, --seed, --set, --episodes, --shard or --record");
      }
      out = o.resume;
      folder = RunFolder::Read(out);
      s = ParseScenario(folder.manifest.scenario, out + "/run.json");
    } else {
      if (o.scenario.path.empty()) throw std::invalid_argument("run: a SCENARIO file (or --resume DIR) is required");
      s = o.scenario.Load();
      if (o.episodes > 0) s.episodes = o.episodes;
      const auto [shard, shards] = ShardOf(o.shard);
      if (o.slurm_script) {
        std::printf("%s", SlurmScript(o, s).c_str());
        code = 0;
        return;
      }
      folder.manifest = RunManifest::For(s, shard, shards);
      if (shards > 1) out = (fs::path(o.out) / ("shard-" + std::to_string(shard) + "-of-" + std::to_string(shards))).string();
    }
    std::vector<Expectation> expectations;
    const nlohmann::json empty = HarvestReport(s, {}, 0.0);
    for (const std::string& text : o.expect) {
      expectations.push_back(ParseExpectation(text));
      ReportValue(empty, expectations.back().key);  // an unknown key is bad input, before any work
    }
    MakePerception(s.perception, 0);  // an unavailable kind is bad input, before any work
    const int cores = std::max(1u, std::thread::hardware_concurrency());
    const int jobs = CheckMemory(s, o.resume.empty() ? o.scenario.path : out + "/run.json", o.jobs > 0 ? o.jobs : cores);
    PrepareOutputPath((fs::path(out) / "report.json").string());
    if (!o.record.empty()) PrepareOutputPath((fs::path(o.record) / "x").string());
    if (o.resume.empty()) {
      if (!o.record.empty()) folder.manifest.record = fs::absolute(o.record).lexically_normal().string();
      folder.WriteManifest(out);
      folder.WriteEpisodes(out);  // a fresh run starts empty
      fs::remove(fs::path(out) / "report.json");
    }

    const std::vector<int> mine = folder.manifest.Episodes();
    std::vector<int> pending;
    for (int e : mine) {
      if (!folder.episodes.count(e)) pending.push_back(e);
    }
    std::fprintf(stderr, "run %s: %zu of %zu episodes to run%s, %d at a time, into %s\n", s.name.c_str(),
                 pending.size(), mine.size(), o.resume.empty() ? "" : " (resumed)", jobs, out.c_str());

    const fs::path self = fs::read_symlink("/proc/self/exe");
    WorkerPool::Options pool;
    pool.jobs = jobs;
    pool.episode_timeout_s = o.episode_timeout_s;
    pool.scratch_dir = (fs::path(out) / "workers").string();
    // What a run killed mid-write left: this process owns the folder now.
    RemoveTemporaries(out);
    RemoveTemporaries(pool.scratch_dir);
    pool.seed = s.seed;
    pool.worker = [&](int index, const std::string& result) {
      std::vector<std::string> argv = {self.string(), "run", "--worker", out, "--worker-episode", std::to_string(index),
                                       "--worker-result", result, "--worker-threads",
                                       std::to_string(std::max(1, cores / jobs))};
      if (!folder.manifest.record.empty()) argv.insert(argv.end(), {"--record", folder.manifest.record});
      for (const std::string& f : o.faults) argv.insert(argv.end(), {"--inject-fault", f});
      return argv;
    };
    const bool tty = isatty(STDERR_FILENO);
    const auto wall0 = std::chrono::steady_clock::now();
    int fresh = 0, harvested = 0, fruit = 0;
    for (const auto& [index, r] : folder.episodes) {
      for (const FruitRecord& f : r.fruits) fruit += 1, harvested += f.outcome == FruitOutcome::kHarvested;
    }
    pool.done = [&](const EpisodeResult& r) {
      folder.episodes[r.episode] = r;
      folder.WriteEpisodes(out);
      ++fresh;
      for (const FruitRecord& f : r.fruits) fruit += 1, harvested += f.outcome == FruitOutcome::kHarvested;
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      const double per_hour = t > 0 ? 3600.0 * fresh / t : 0.0;
      const int left = static_cast<int>(mine.size() - folder.episodes.size());
      const auto [lo, hi] = Wilson95(harvested, fruit);
      char line[256];
      std::snprintf(line, sizeof line,
                    "[%zu/%zu] %.0f episodes/h, ETA %s, success %.1f %% (95 %%: %.1f - %.1f) of %d fruit%s%s",
                    folder.episodes.size(), mine.size(), per_hour, Hms(per_hour > 0 ? 3600.0 * left / per_hour : 0).c_str(),
                    fruit ? 100.0 * harvested / fruit : 0.0, 100.0 * lo, 100.0 * hi, fruit,
                    r.status == EpisodeStatus::kOk ? "" : (std::string("; episode ") + std::to_string(r.episode) + " " +
                                                            ToString(r.status)).c_str(),
                    tty ? "   " : "");
      std::fprintf(stderr, "%s%s%s", tty ? "\r" : "", line, tty ? "" : "\n");
      std::fflush(stderr);
    };
    bool finished = false;
    {
      const StopSignals signals;
      pool.stop = [] { return StopSignals::Requested(); };
      finished = WorkerPool::Run(pending, pool);
    }
    if (tty) std::fprintf(stderr, "\n");
    if (!finished) {
      std::fprintf(stderr, "stopped: %zu of %zu episodes recorded in %s; `pomona run --resume %s` runs the rest\n",
                   folder.episodes.size(), mine.size(), out.c_str(), out.c_str());
      code = 130;
      return;
    }
    std::error_code ec;
    fs::remove(pool.scratch_dir, ec);  // empty unless a failed episode left its log there
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const nlohmann::json report = HarvestReport(s, folder.Results(), wall);
    WriteFileAtomic((fs::path(out) / "report.json").string(), report.dump(2) + "\n");
    std::printf("%s", SummaryTable(report).c_str());
    std::printf("wrote %s/{run.json,episodes.jsonl,report.json}\n", out.c_str());
    code = 0;
    for (const Expectation& x : expectations) {
      const double v = ReportValue(report, x.key);
      const bool ok = x.at_least ? v >= x.value : v <= x.value;
      std::printf("expect %-36s %s (%s = %g)\n", x.text.c_str(), ok ? "met" : "MISSED", x.key.c_str(), v);
      if (!ok) code = 3;
    }
  });
}

}  // namespace pomona
