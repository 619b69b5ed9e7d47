// pomona dataset: a labelled synthetic RGB-D dataset, in one process or in --jobs worker
// processes that each write the frames of every J-th scene (frame i depends only on the
// scenario, the seed and i, so any --jobs and --resume give the same files).
#include <signal.h>
#include <stdlib.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "common/atomic_file.h"
#include "episode/batch.h"
#include "sim/dataset_writer.h"
#include "tools/commands.h"
#include "tools/memory_check.h"
#include "tools/progress.h"
#include "tools/scenario_args.h"
#include "tools/stop_signals.h"

namespace pomona {
namespace {

namespace fs = std::filesystem;

// A worker's log as it grows: the frames it has reported done ("frame N" lines), read from where
// the last look stopped.
struct WorkerLog {
  std::ifstream in;
  int frames = 0;
  void Poll() {
    if (!in.is_open()) return;
    std::string line;
    for (std::streampos at = in.tellg(); std::getline(in, line); at = in.tellg()) {
      if (in.eof()) {  // a line still being written: read it again next time
        in.clear();
        in.seekg(at);
        return;
      }
      frames += line.rfind("frame ", 0) == 0;
    }
    in.clear();
  }
};

// Runs `jobs` workers, each `pomona dataset` on a copy of the scenario in DIR/workers with
// --worker-part (j + 1)/jobs; returns false when stopped by SIGINT or SIGTERM. Throws
// std::runtime_error naming the log of a worker that failed.
bool RunWorkers(const Scenario& s, const DatasetOptions& d, const std::string& split, int jobs, ProgressBar& bar) {
  const fs::path scratch = fs::path(d.out) / "workers";
  fs::create_directories(scratch);
  const std::string scenario = (scratch / "scenario.yaml").string();
  WriteFileAtomic(scenario, DumpScenario(s));
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  // Each worker rasterises on its own thread: with a worker per core, Mesa's rasteriser threads
  // only contend (unless the user set their number).
  setenv("LP_NUM_THREADS", "0", 0);
  std::vector<pid_t> pids;
  std::vector<WorkerLog> logs(jobs);
  std::vector<std::string> log_paths;
  auto stop_all = [&] {
    for (pid_t p : pids) {
      if (p > 0) kill(-p, SIGKILL);
    }
    for (pid_t p : pids) {
      if (p > 0) waitpid(p, nullptr, 0);
    }
  };
  for (int j = 0; j < jobs; ++j) {
    log_paths.push_back((scratch / ("part_" + std::to_string(j) + ".log")).string());
    try {
      pids.push_back(SpawnWorker({self, "dataset", scenario, "--frames", std::to_string(d.frames), "--out", d.out,
                                  "--split", split, "--randomise", d.randomise ? "on" : "off", "--conditions",
                                  d.conditions, "--frames-per-scene",
                                  std::to_string(d.frames_per_scene), "--worker-part",
                                  std::to_string(j + 1) + "/" + std::to_string(jobs)},
                                 log_paths.back()));
    } catch (...) {
      stop_all();
      throw;
    }
    logs[j].in.open(log_paths.back());
  }
  int running = jobs;
  while (running > 0) {
    if (StopSignals::Requested()) {
      stop_all();
      return false;
    }
    int done = 0;  // each worker reports its part's frames, those already there included
    for (WorkerLog& l : logs) l.Poll(), done += l.frames;
    bar.Update(done, d.frames);
    for (int j = 0; j < jobs; ++j) {
      int status = 0;
      if (pids[j] <= 0 || waitpid(pids[j], &status, WNOHANG) != pids[j]) continue;
      pids[j] = 0;
      --running;
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        stop_all();
        throw std::runtime_error("dataset worker " + std::to_string(j) + " of " + std::to_string(jobs) +
                                 " failed; its log: " + log_paths[j]);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  fs::remove_all(scratch);
  return true;
}

}  // namespace

void AddDatasetCommand(CLI::App& app, int& code) {
  struct Options {
    ScenarioArgs scenario;
    DatasetOptions dataset;
    std::string split = "train:0.8,val:0.2";
    std::string randomise = "on";
    int jobs = 1;
    std::string worker_part;  // "I/J": worker I (from 1) of --jobs J
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "dataset", "Write a labelled synthetic RGB-D dataset (COCO masks, ground-truth grasps)");
  opts->scenario.AddTo(*sub);
  sub->add_option("--frames", opts->dataset.frames, "number of frames")
      ->required()
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--out", opts->dataset.out, "output folder")->required();
  sub->add_option("--split", opts->split, "named fractions of the frames")
      ->capture_default_str();
  sub->add_flag("--resume", opts->dataset.resume,
                "continue an interrupted run in the same folder (skips finished frames)");
  sub->add_option("--randomise", opts->randomise, "per-frame lighting and colour randomisation")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  sub->add_option("--conditions", opts->dataset.conditions,
                  "light and camera of the frames: nominal (the scenario's render section), a field condition "
                  "(front_lit, backlit, overcast, low_sun, dusk: with the field scene and the colour sensor), or "
                  "field (a mix of them all, docs/cameras.md), or each (all of them in turn, for condition tables)")
      ->check(CLI::IsMember(DatasetConditions()))
      ->capture_default_str();
  sub->add_option("--frames-per-scene", opts->dataset.frames_per_scene,
                  "frames taken of each generated orchard section")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  sub->add_option("--jobs", opts->jobs,
                  "worker processes, each writing every J-th scene's frames (the files are the same for any J)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  sub->add_option("--worker-part", opts->worker_part)->group("");  // the worker side, hidden
  sub->callback([opts, &code] {
    const Scenario s = opts->scenario.Load();
    DatasetOptions& d = opts->dataset;
    d.split = ParseSplit(opts->split);
    d.randomise = opts->randomise == "on";
    if (!opts->worker_part.empty()) {
      // A worker ends with its coordinator, even one killed with SIGKILL.
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() == 1) return;
      const auto [part, parts] = ParseShard(opts->worker_part);
      WriteDatasetFrames(s, d, part - 1, parts, [&](int done, int) {
        std::printf("frame %d\n", done);
        std::fflush(stdout);
      });
      code = 0;
      return;
    }
    const int jobs = CheckMemory(s, opts->scenario.path, opts->jobs);
    ProgressBar bar("dataset", "frames");
    const auto t0 = std::chrono::steady_clock::now();
    DatasetResult r;
    if (jobs <= 1) {
      r = WriteDataset(s, d, [&](int done, int total) { bar.Update(done, total); });
    } else {
      PrepareDataset(s, d);
      r.frames_skipped = DatasetFramesDone(d);
      bool finished = false;
      {
        const StopSignals signals;
        finished = RunWorkers(s, d, opts->split, jobs, bar);
      }
      if (!finished) {
        std::fprintf(stderr, "\nstopped: %d of %d frames done in %s; `pomona dataset ... --resume` writes the rest\n",
                     DatasetFramesDone(d), d.frames, d.out.c_str());
        code = 130;
        return;
      }
      r.frames_written = d.frames - r.frames_skipped;
      r.annotations = AssembleDataset(s, d);
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    bar.Finish();
    std::printf("dataset  %s: %d frames written, %d already there, %d annotations, %.1f s "
                "(%.1f frames/s)\n",
                d.out.c_str(), r.frames_written, r.frames_skipped, r.annotations,
                r.seconds, r.seconds > 0 ? r.frames_written / r.seconds : 0.0);
    code = 0;
  });
}

}  // namespace pomona
