#include "tools/scenario_args.h"

#include <filesystem>

namespace pomona {

void ScenarioArgs::AddTo(CLI::App& sub, bool required) {
  sub.add_option("scenario", path, "scenario YAML file")->required(required);
  sub.add_option("--seed", seed, "replaces the scenario's seed");
  sub.add_option("--set", sets, "override a scenario key, e.g. --set orchard.trees=3 (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

Scenario ScenarioArgs::Load() const {
  std::vector<std::string> overrides = sets;
  if (seed) overrides.push_back("seed=" + std::to_string(*seed));
  return LoadScenario(path, overrides);
}

void PrepareOutputPath(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec || !std::filesystem::is_directory(parent)) {
    throw std::invalid_argument("cannot create output folder '" + parent.string() + "'");
  }
}

}  // namespace pomona
