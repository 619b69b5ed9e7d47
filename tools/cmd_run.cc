// pomona run: seeded harvest episodes, report.json, episodes.jsonl and a summary table.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "common/atomic_file.h"
#include "perception/a3n/a3n_perception.h"
#include "episode/make_perception.h"
#include "sim/renderer.h"
#include "tools/commands.h"
#include "episode/episode.h"
#include "episode/report.h"
#include "tools/scenario_args.h"

namespace pomona {

void AddRunCommand(CLI::App& app, int& code) {
  struct Options {
    ScenarioArgs scenario;
    int episodes = 0;
    std::string out = "out/run";
    std::vector<std::string> expect;
    std::string record;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "run", "Harvest seeded orchard sections: scan, map, plan, pick; report the success rate and why "
             "each fruit was missed");
  opts->scenario.AddTo(*sub);
  sub->add_option("--episodes", opts->episodes, "episodes, each a new orchard section (default: the scenario's)")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--out", opts->out, "folder for report.json and episodes.jsonl")->capture_default_str();
  sub->add_option("--expect", opts->expect,
                  "KEY>=VALUE or KEY<=VALUE on a numeric report key (e.g. success_rate>=0.8, "
                  "cycle_time_s.median<=8); exit 3 when one is missed (repeatable)");
  sub->add_option("--record", opts->record,
                  "write an overview video with the planned paths, the wrist view of each pick and "
                  "the final OctoMap (.bt) of each episode to this folder")
      ->type_name("DIR");
  sub->callback([opts, &code] {
    Scenario s = opts->scenario.Load();
    if (opts->episodes > 0) s.episodes = opts->episodes;
    std::vector<Expectation> expectations;
    const nlohmann::json empty = HarvestReport(s, {}, 0.0);
    for (const std::string& text : opts->expect) {
      expectations.push_back(ParseExpectation(text));
      ReportValue(empty, expectations.back().key);  // an unknown key is bad input, before any work
    }
    MakePerception(s.perception, 0);  // an unavailable kind is bad input, before any work
    if (s.perception.kind == PerceptionKind::kA3n) a3n::TuneTorchForCpu(0);
    const std::filesystem::path out(opts->out);
    PrepareOutputPath((out / "report.json").string());
    if (!opts->record.empty()) PrepareOutputPath((std::filesystem::path(opts->record) / "x").string());

    const bool tty = isatty(STDERR_FILENO);
    const auto wall0 = std::chrono::steady_clock::now();
    std::unique_ptr<Renderer> renderer;
    std::vector<EpisodeResult> results;
    std::string lines;
    for (int e = 0; e < s.episodes; ++e) {
      EpisodeOptions eo;
      eo.record_dir = opts->record;
      eo.status = [&](const std::string& line) {
        std::fprintf(stderr, "%s[%d/%d] %-60s%s", tty ? "\r" : "", e + 1, s.episodes, line.c_str(), tty ? "" : "\n");
        std::fflush(stderr);
      };
      results.push_back(RunEpisode(s, e, renderer, eo));
      const EpisodeResult& r = results.back();
      int harvested = 0;
      for (const FruitRecord& f : r.fruits) harvested += f.outcome == FruitOutcome::kHarvested;
      eo.status("harvested " + std::to_string(harvested) + " of " + std::to_string(r.fruits.size()) + " (" +
                std::to_string(static_cast<int>(r.sim_time_s)) + " s simulated)");
      if (tty) std::fprintf(stderr, "\n");
      lines += r.ToJson().dump() + "\n";
      WriteFileAtomic((out / "episodes.jsonl").string(), lines);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const nlohmann::json report = HarvestReport(s, results, wall);
    WriteFileAtomic((out / "report.json").string(), report.dump(2) + "\n");
    std::printf("%s", SummaryTable(report).c_str());
    std::printf("wrote %s/{report.json,episodes.jsonl}\n", opts->out.c_str());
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
