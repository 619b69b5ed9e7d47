// pomona merge: the shards of one run (or any folders holding parts of it) into the report one
// run of all its episodes gives.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "common/atomic_file.h"
#include "episode/batch.h"
#include "episode/report.h"
#include "tools/commands.h"
#include "tools/scenario_args.h"

namespace pomona {
namespace fs = std::filesystem;

namespace {

// Why folders a and b are not parts of one run, or "".
std::string Differs(const RunManifest& a, const RunManifest& b) {
  if (a.name != b.name) return "scenario '" + a.name + "' against '" + b.name + "'";
  if (a.seed != b.seed) return "seed " + std::to_string(a.seed) + " against " + std::to_string(b.seed);
  if (a.episodes != b.episodes) {
    return std::to_string(a.episodes) + " episodes in all against " + std::to_string(b.episodes);
  }
  if (a.version != b.version) return "Pomona " + a.version + " against " + b.version;
  if (a.scenario != b.scenario) return "different scenario settings";
  return "";
}

}  // namespace

void AddMergeCommand(CLI::App& app, int& code) {
  struct Options {
    std::vector<std::string> dirs;
    std::string out;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "merge", "Combine the shards of one run (pomona run --shard, Slurm array tasks) into one run folder "
               "and its report");
  sub->add_option("dirs", opts->dirs, "run folders, each part of the same run")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--out", opts->out, "folder for the merged run.json, episodes.jsonl and report.json")->required();
  sub->callback([opts, &code] {
    RunFolder merged;
    std::map<int, std::string> from;  // which folder each episode came from
    double wall = 0.0;
    for (size_t k = 0; k < opts->dirs.size(); ++k) {
      const std::string& dir = opts->dirs[k];
      if (fs::exists(opts->out) && fs::equivalent(dir, opts->out)) {
        throw std::invalid_argument("merge: --out " + opts->out + " is one of the folders merged");
      }
      const RunFolder f = RunFolder::Read(dir);
      if (k == 0) {
        merged.manifest = f.manifest;
      } else if (const std::string why = Differs(merged.manifest, f.manifest); !why.empty()) {
        throw std::invalid_argument("merge: " + opts->dirs[0] + " and " + dir + " are not parts of one run: " + why);
      }
      for (const auto& [index, r] : f.episodes) {
        if (from.count(index)) {
          throw std::invalid_argument("merge: episode " + std::to_string(index) + " is in both " + from[index] +
                                      " and " + dir);
        }
        from[index] = dir;
        merged.episodes[index] = r;
      }
      std::ifstream report(fs::path(dir) / "report.json");
      if (report) wall += nlohmann::json::parse(report, nullptr, false).value("wall_time_s", 0.0);
    }
    std::string missing;
    int n_missing = 0;
    for (int e = 0; e < merged.manifest.episodes; ++e) {
      if (merged.episodes.count(e)) continue;
      if (++n_missing <= 10) missing += (missing.empty() ? "" : ", ") + std::to_string(e);
    }
    if (n_missing > 0) {
      throw std::invalid_argument("merge: " + std::to_string(n_missing) + " of the run's " +
                                  std::to_string(merged.manifest.episodes) + " episodes are in none of the folders (" +
                                  missing + (n_missing > 10 ? ", ..." : "") +
                                  "); pomona run --resume the shard that holds them");
    }
    merged.manifest.shard = merged.manifest.shards = 1;
    const Scenario s = ParseScenario(merged.manifest.scenario, opts->dirs[0] + "/run.json");
    PrepareOutputPath((fs::path(opts->out) / "report.json").string());
    merged.WriteManifest(opts->out);
    merged.WriteEpisodes(opts->out);
    const nlohmann::json report = HarvestReport(s, merged.Results(), wall);
    WriteFileAtomic((fs::path(opts->out) / "report.json").string(), report.dump(2) + "\n");
    std::printf("%s", SummaryTable(report).c_str());
    std::printf("merged %zu folders: wrote %s/{run.json,episodes.jsonl,report.json}\n", opts->dirs.size(),
                opts->out.c_str());
    code = 0;
  });
}

}  // namespace pomona
