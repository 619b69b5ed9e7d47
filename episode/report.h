#pragma once

// report.json of `pomona run`: what every episode did, summed (schema in docs/formats.md), the
// terminal's summary table, and --expect thresholds on its numeric keys.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/scenario.h"
#include "episode/episode.h"

namespace pomona {

// The Wilson score 95 % interval of a proportion k / n ({0, 0} for n = 0).
std::pair<double, double> Wilson95(int k, int n);

// Episodes that did not end kOk are counted apart (episodes_failed, failed_episodes), never in the
// harvest figures. Every key is present even for no episodes (so --expect keys can be checked up front).
nlohmann::json HarvestReport(const Scenario& s, const std::vector<EpisodeResult>& episodes, double wall_time_s);

std::string SummaryTable(const nlohmann::json& report);

// KEY>=VALUE or KEY<=VALUE; KEY a numeric report key, nested ones with dots
// (cycle_time_s.median, outcomes.slip).
struct Expectation {
  std::string key;
  bool at_least = true;
  double value = 0.0;
  std::string text;  // as given
};
// Throws std::invalid_argument for a malformed expression.
Expectation ParseExpectation(const std::string& text);
// The report's value for the key; throws std::invalid_argument when it has no such numeric key.
double ReportValue(const nlohmann::json& report, const std::string& key);

}  // namespace pomona
