// Runs episode 0 of the scenario given on the command line through Pomona's public API and
// checks the report it returns: every fruit in reach has one outcome, and the rates agree with
// the counts. Prints the summary table; exit 1 when a check fails.
#include <cmath>
#include <cstdio>

#include "episode/episode.h"
#include "episode/report.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: harvest_one SCENARIO\n");
    return 2;
  }
  pomona::EpisodeRunner runner(pomona::LoadScenario(argv[1]));
  const pomona::EpisodeResult episode = runner.Run(0);
  const nlohmann::json report = pomona::HarvestReport(runner.scenario(), {episode}, episode.wall_time_s);
  std::printf("%s", pomona::SummaryTable(report).c_str());

  const int total = report.at("fruits_total");
  int outcomes = 0;
  for (const auto& [name, count] : report.at("outcomes").items()) outcomes += count.get<int>();
  const int harvested = report.at("outcomes").at("harvested");
  const double rate = report.at("success_rate");
  const bool ok = total > 0 && outcomes == total && total == static_cast<int>(episode.fruits.size()) &&
                  std::abs(rate - static_cast<double>(harvested) / total) < 1e-9;
  std::printf("consumer: %d fruit, %d outcomes, %d harvested, success rate %.3f: %s\n", total, outcomes,
              harvested, rate, ok ? "ok" : "INCONSISTENT");
  return ok ? 0 : 1;
}
