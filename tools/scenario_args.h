#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/scenario.h"

namespace pomona {

// The options every scenario-reading subcommand shares: SCENARIO, --seed N, --set key=value.
struct ScenarioArgs {
  std::string path;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;

  // SCENARIO is a required positional unless `required` is false (then `path` may stay empty).
  void AddTo(CLI::App& sub, bool required = true);
  // Loads and validates; throws ConfigError (exit code 2).
  Scenario Load() const;
};

// Creates the parent folders of an output path; throws std::invalid_argument if it cannot.
void PrepareOutputPath(const std::string& path);

}  // namespace pomona
