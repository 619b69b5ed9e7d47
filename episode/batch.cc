#include "episode/batch.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "common/atomic_file.h"
#include "episode/json_read.h"
#include "episode/version.h"

extern char** environ;

namespace pomona {
namespace fs = std::filesystem;

std::string PomonaVersion() { return std::string(kPomonaVersion) + "+" + kPomonaRevision; }

RunManifest RunManifest::For(const Scenario& s, int shard, int shards) {
  ShardEpisodes(s.episodes, shard, shards);  // checks the shard
  RunManifest m;
  m.scenario = DumpScenario(s);
  m.name = s.name;
  m.seed = s.seed;
  m.episodes = s.episodes;
  m.shard = shard;
  m.shards = shards;
  m.version = PomonaVersion();
  return m;
}

nlohmann::json RunManifest::ToJson() const {
  return {{"name", name},     {"seed", seed},     {"episodes", episodes}, {"shard", shard},
          {"shards", shards}, {"version", version}, {"record", record}, {"scenario", scenario}};
}

RunManifest RunManifest::FromJson(const nlohmann::json& j) {
  RunManifest m;
  try {
    if (!j.is_object()) throw std::invalid_argument("not a JSON object");
    m.name = JsonGet<std::string>(j, "name");
    m.seed = JsonGet<std::uint64_t>(j, "seed");
    m.episodes = JsonGet<int>(j, "episodes");
    m.shard = JsonGet<int>(j, "shard");
    m.shards = JsonGet<int>(j, "shards");
    m.version = JsonGet<std::string>(j, "version");
    m.scenario = JsonGet<std::string>(j, "scenario");
    m.record = j.contains("record") ? JsonGet<std::string>(j, "record") : "";
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("run manifest: ") + e.what());
  }
  ShardEpisodes(m.episodes, m.shard, m.shards);
  return m;
}

std::vector<int> RunManifest::Episodes() const { return ShardEpisodes(episodes, shard, shards); }

std::vector<int> ShardEpisodes(int episodes, int shard, int shards) {
  if (shards < 1 || shard < 1 || shard > shards) {
    throw std::invalid_argument("shard " + std::to_string(shard) + "/" + std::to_string(shards) +
                                ": needs 1 <= I <= K");
  }
  std::vector<int> out;
  for (int e = shard - 1; e < episodes; e += shards) out.push_back(e);
  return out;
}

std::pair<int, int> ParseShard(const std::string& text) {
  const size_t slash = text.find('/');
  int i = 0, k = 0;
  char rest = 0;
  if (slash == std::string::npos || std::sscanf(text.c_str(), "%d/%d%c", &i, &k, &rest) != 2) {
    throw std::invalid_argument("--shard '" + text + "': expected I/K, e.g. 2/8");
  }
  ShardEpisodes(0, i, k);
  return {i, k};
}

RunFolder RunFolder::Read(const std::string& dir) {
  RunFolder f;
  const fs::path manifest = fs::path(dir) / "run.json";
  std::ifstream in(manifest);
  if (!in) throw std::invalid_argument("'" + dir + "' is not a run folder: no " + manifest.string());
  try {
    f.manifest = RunManifest::FromJson(nlohmann::json::parse(in));
  } catch (const std::exception& e) {
    throw std::invalid_argument(manifest.string() + ": " + e.what());
  }
  const std::vector<int> mine = f.manifest.Episodes();
  const fs::path rows = fs::path(dir) / "episodes.jsonl";
  std::ifstream lines(rows);
  std::string line;
  for (int n = 1; std::getline(lines, line); ++n) {
    if (line.empty()) continue;
    const std::string where = rows.string() + " line " + std::to_string(n);
    EpisodeResult r;
    try {
      r = EpisodeResult::FromJson(nlohmann::json::parse(line));
    } catch (const std::exception& e) {
      throw std::invalid_argument(where + ": " + e.what());
    }
    if (!std::binary_search(mine.begin(), mine.end(), r.episode)) {
      throw std::invalid_argument(where + ": episode " + std::to_string(r.episode) + " is not one of shard " +
                                  std::to_string(f.manifest.shard) + "/" + std::to_string(f.manifest.shards));
    }
    const int index = r.episode;
    if (!f.episodes.emplace(index, std::move(r)).second) {
      throw std::invalid_argument(where + ": episode " + std::to_string(index) + " is recorded twice");
    }
  }
  return f;
}

void RunFolder::WriteManifest(const std::string& dir) const {
  WriteFileAtomic((fs::path(dir) / "run.json").string(), manifest.ToJson().dump(2) + "\n");
  WriteFileAtomic((fs::path(dir) / "scenario.yaml").string(), manifest.scenario);
}

void RunFolder::WriteEpisodes(const std::string& dir) const {
  std::string text;
  for (const auto& [index, r] : episodes) text += r.ToJson().dump() + "\n";
  WriteFileAtomic((fs::path(dir) / "episodes.jsonl").string(), text);
}

std::vector<EpisodeResult> RunFolder::Results() const {
  std::vector<EpisodeResult> out;
  for (const auto& [index, r] : episodes) out.push_back(r);
  return out;
}

namespace {

struct Worker {
  pid_t pid = 0;
  int index = 0;
  std::string result, log;
  std::chrono::steady_clock::time_point start;
};

// The last non-empty line of a worker's log, for the reason of a crash.
std::string LastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    const size_t cr = line.find_last_of('\r');
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (!line.empty()) last = line;
  }
  return last;
}

EpisodeResult Failed(int index, std::uint64_t seed, EpisodeStatus status, const std::string& reason) {
  EpisodeResult r;
  r.episode = index;
  r.seed = EpisodeSeed(seed, index);
  r.status = status;
  r.reason = reason;
  return r;
}

// What a worker that exited left: its result, or why there is none.
EpisodeResult Collect(const Worker& w, int wait_status, std::uint64_t seed) {
  if (WIFSIGNALED(wait_status)) {
    const int sig = WTERMSIG(wait_status);
    std::string reason = "the worker was killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
    const std::string last = LastLine(w.log);
    if (!last.empty()) reason += "; its last output: " + last;
    return Failed(w.index, seed, EpisodeStatus::kCrashed, reason);
  }
  const int code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
  std::ifstream in(w.result);
  if (code != 0 || !in) {
    std::string reason = "the worker exited with code " + std::to_string(code) + " and no result";
    const std::string last = LastLine(w.log);
    if (!last.empty()) reason += "; its last output: " + last;
    return Failed(w.index, seed, EpisodeStatus::kCrashed, reason);
  }
  try {
    EpisodeResult r = EpisodeResult::FromJson(nlohmann::json::parse(in));
    if (r.episode != w.index) throw std::invalid_argument("it is of episode " + std::to_string(r.episode));
    return r;
  } catch (const std::exception& e) {
    return Failed(w.index, seed, EpisodeStatus::kCrashed, std::string("the worker's result is unreadable: ") + e.what());
  }
}

}  // namespace

pid_t SpawnWorker(const std::vector<std::string>& argv, const std::string& log) {
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // A process group of its own: a timeout or a stop kills whatever the worker started, and a
  // terminal's Ctrl-C reaches the coordinator alone, which stops the workers itself.
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int err = posix_spawn(&pid, args[0], &files, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attr);
  if (err != 0) throw std::runtime_error("cannot start worker '" + argv[0] + "': " + std::strerror(err));
  return pid;
}

bool WorkerPool::Run(const std::vector<int>& indices, const Options& o) {
  fs::create_directories(o.scratch_dir);
  std::vector<Worker> running;
  size_t next = 0;
  auto stop_all = [&] {
    for (const Worker& w : running) kill(-w.pid, SIGKILL);
    for (const Worker& w : running) waitpid(w.pid, nullptr, 0);
    running.clear();
  };
  while (next < indices.size() || !running.empty()) {
    if (o.stop && o.stop()) {
      stop_all();
      return false;
    }
    while (next < indices.size() && static_cast<int>(running.size()) < std::max(1, o.jobs)) {
      Worker w;
      w.index = indices[next++];
      const std::string stem = (fs::path(o.scratch_dir) / ("episode_" + std::to_string(w.index))).string();
      w.result = stem + ".json";
      w.log = stem + ".log";
      fs::remove(w.result);
      try {
        w.pid = SpawnWorker(o.worker(w.index, w.result), w.log);
      } catch (...) {
        stop_all();
        throw;
      }
      w.start = std::chrono::steady_clock::now();
      running.push_back(w);
    }
    bool any = false;
    for (size_t k = 0; k < running.size();) {
      Worker& w = running[k];
      int status = 0;
      const pid_t done = waitpid(w.pid, &status, WNOHANG);
      EpisodeResult r;
      if (done == w.pid) {
        kill(-w.pid, SIGKILL);  // anything the worker left behind
        r = Collect(w, status, o.seed);
      } else if (o.episode_timeout_s > 0.0 &&
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - w.start).count() >
                     o.episode_timeout_s) {
        kill(-w.pid, SIGKILL);
        waitpid(w.pid, nullptr, 0);
        char reason[128];
        std::snprintf(reason, sizeof reason, "still running after the episode timeout of %g s; the worker was killed",
                      o.episode_timeout_s);
        r = Failed(w.index, o.seed, EpisodeStatus::kTimedOut, reason);
      } else {
        ++k;
        continue;
      }
      fs::remove(w.result);
      if (r.status == EpisodeStatus::kOk) fs::remove(w.log);  // a failed one's log is kept
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
      any = true;
      if (o.done) o.done(r);
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

}  // namespace pomona
