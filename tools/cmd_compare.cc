// pomona compare: two runs of the same episodes, paired by episode seed and fruit, and a verdict.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "common/atomic_file.h"
#include "episode/batch.h"
#include "episode/compare.h"
#include "tools/commands.h"
#include "tools/scenario_args.h"

namespace pomona {
namespace fs = std::filesystem;

void AddCompareCommand(CLI::App& app, int& code) {
  struct Options {
    std::string base, next, out;
    bool json = false, fail_on_regression = false;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "compare", "Is NEW better than BASE? Two runs of the same episodes paired by seed and fruit: the "
                 "success-rate difference with a paired bootstrap interval, McNemar's exact test, a verdict");
  sub->add_option("base", opts->base, "run folder of the baseline")->required()->check(CLI::ExistingDirectory);
  sub->add_option("new", opts->next, "run folder of the change")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--out", opts->out, "also write compare.md and compare.json to this folder")->type_name("DIR");
  sub->add_flag("--json", opts->json, "print the JSON instead of the Markdown");
  sub->add_flag("--fail-on-regression", opts->fail_on_regression, "exit 3 when NEW is worse at 95 % (for CI gates)");
  sub->callback([opts, &code] {
    const RunFolder base = RunFolder::Read(opts->base), next = RunFolder::Read(opts->next);
    if (base.manifest.name != next.manifest.name) {
      throw std::invalid_argument("compare: " + opts->base + " is a run of '" + base.manifest.name + "', " +
                                  opts->next + " of '" + next.manifest.name + "': different scenarios");
    }
    auto incomplete = [](const RunFolder& f) { return f.episodes.size() != f.manifest.Episodes().size(); };
    for (const auto* f : {&base, &next}) {
      if (incomplete(*f)) {
        throw std::invalid_argument("compare: " + std::string(f == &base ? opts->base : opts->next) +
                                    " is an unfinished run (pomona run --resume it first)");
      }
    }
    Comparison c;
    try {
      c = Compare(base.Results(), next.Results());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("compare: " + opts->base + " and " + opts->next + ": " + e.what());
    }
    const std::string md = c.Markdown(opts->base, opts->next);
    const std::string json = c.ToJson().dump(2) + "\n";
    if (!opts->out.empty()) {
      PrepareOutputPath((fs::path(opts->out) / "compare.md").string());
      WriteFileAtomic((fs::path(opts->out) / "compare.md").string(), md);
      WriteFileAtomic((fs::path(opts->out) / "compare.json").string(), json);
    }
    std::printf("%s", opts->json ? json.c_str() : md.c_str());
    code = opts->fail_on_regression && c.verdict == Comparison::Verdict::kWorse ? 3 : 0;
  });
}

}  // namespace pomona
