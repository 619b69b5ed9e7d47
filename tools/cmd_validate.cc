#include <cstdio>
#include <iostream>

#include "common/scenario.h"
#include "common/system_memory.h"
#include "sim/memory_estimate.h"
#include "tools/commands.h"

namespace pomona {

void AddValidateCommand(CLI::App& app, int& code) {
  struct Options {
    std::vector<std::string> files;
    std::vector<std::string> sets;
    bool print = false;
    bool memory = false;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "validate", "Check scenario files: every key known, of the right type and in range");
  sub->add_option("files", opts->files, "scenario YAML files")->required();
  sub->add_option("--set", opts->sets, "override a key before checking (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  sub->add_flag("--print", opts->print, "print the effective scenario (defaults filled in)");
  sub->add_flag("--memory", opts->memory,
                "estimate the memory an episode needs (generates the first trees), against what is available");
  sub->callback([opts, &code] {
    int bad = 0;
    for (const std::string& file : opts->files) {
      try {
        const Scenario s = LoadScenario(file, opts->sets);
        std::printf("ok       %s (%s, %d %s trees, %d fruit per tree)\n", file.c_str(),
                    s.name.c_str(), s.orchard.trees, s.orchard.architecture.c_str(),
                    s.orchard.fruit.per_tree);
        if (opts->memory) {
          std::printf("         an episode needs %s; %s available\n", EstimateEpisodeMemory(s).Describe().c_str(),
                      GiB(AvailableMemoryBytes()).c_str());
        }
        if (opts->print) std::cout << DumpScenario(s) << "\n";
      } catch (const ConfigError& e) {
        std::fprintf(stderr, "invalid  %s\n", e.what());
        ++bad;
      }
    }
    code = bad > 0 ? 2 : 0;
  });
}

}  // namespace pomona
