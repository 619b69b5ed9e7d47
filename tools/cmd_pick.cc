#include <cstdio>
#include <filesystem>
#include <memory>

#include "episode/pick.h"
#include "perception/a3n/a3n_perception.h"
#include "sim/orchard_generator.h"
#include "sim/renderer.h"
#include "tools/commands.h"
#include "tools/memory_check.h"
#include "tools/scenario_args.h"

namespace pomona {

void AddPickCommand(CLI::App& app, int& code) {
  struct Options {
    ScenarioArgs scenario;
    std::string fruit;
    bool oracle = false;
    bool json = false;
    std::string record;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "pick",
      "Pick chosen fruit as `pomona run` does: scan, map, plan a collision-free pick, pull, bin; judge each");
  opts->scenario.AddTo(*sub);
  sub->add_option("--fruit", opts->fruit,
                  "fruit id (as in `pomona orchard`) or 'all' (every fruit within the arm's reach)")
      ->required();
  sub->add_flag("--oracle", opts->oracle, "ground-truth perception (perception.kind=oracle)");
  sub->add_flag("--json", opts->json, "print one JSON object per fruit");
  sub->add_option("--record,--render", opts->record,
                  "write the overview video, each pick's overview and wrist views and the OctoMap here")
      ->type_name("DIR");
  sub->callback([opts, &code] {
    Scenario s = opts->scenario.Load();
    if (opts->oracle) s.perception.kind = PerceptionKind::kOracle;
    CheckMemory(s, opts->scenario.path);
    Orchard orchard = GenerateOrchard(s.orchard, s.seed);
    std::vector<int> targets;  // empty: every fruit within reach
    if (opts->fruit != "all") {
      char* end = nullptr;
      const long id = std::strtol(opts->fruit.c_str(), &end, 10);
      if (!end || *end != '\0' || id < 1 || id > static_cast<long>(orchard.fruits.size())) {
        throw std::invalid_argument("--fruit " + opts->fruit + ": expected 'all' or an id in [1, " +
                                    std::to_string(orchard.fruits.size()) + "]");
      }
      targets.push_back(static_cast<int>(id - 1));
    }
    if (s.perception.kind == PerceptionKind::kA3n) a3n::TuneTorchForCpu(0);
    if (!opts->record.empty()) std::filesystem::create_directories(opts->record);

    Renderer renderer;
    EpisodeOptions eo;
    eo.record_dir = opts->record;
    eo.status = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    const PickRun run = PlannedPick(s, std::move(orchard), targets, renderer, eo);
    int harvested = 0, plannable = 0;
    for (const PickResult& r : run.fruit) {
      harvested += r.outcome == FruitOutcome::kHarvested;
      plannable += r.outcome != FruitOutcome::kNoIk && r.outcome != FruitOutcome::kNoPath;
      if (opts->json) {
        std::printf("%s\n", r.ToJson().dump().c_str());
      } else {
        std::string phases;
        for (const auto& [phase, t] : r.phase_s) {
          char p[48];
          std::snprintf(p, sizeof p, " %s %.1f", phase.c_str(), t);
          phases += p;
        }
        std::printf("fruit %-4d %-13s detached %-3s in bin %-3s fingers %d  max branch impulse %.3f N s  "
                    "%.1f s:%s\n",
                    r.fruit_id, ToString(r.outcome), r.detached ? "yes" : "no", r.in_bin ? "yes" : "no",
                    r.fingers_in_contact, r.max_branch_impulse, r.sim_time_s, phases.empty() ? " -" : phases.c_str());
      }
      std::fflush(stdout);
    }
    if (!opts->json) {
      std::printf("harvested %d of %zu (%d of the %d it could plan a pick for)\n", harvested, run.fruit.size(),
                  harvested, plannable);
    }
    code = 0;
  });
}

}  // namespace pomona
