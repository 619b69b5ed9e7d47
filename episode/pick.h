#pragma once

// `pomona pick`: the harvest's own planned pick, aimed at chosen fruit. The scenario's orchard
// (its seed, as episode 0 of `pomona run`), the harvest loop scanning as its strategy does, with
// the scenario's perception, then picking only the estimates of the chosen fruit; each judged
// as `pomona run` judges it.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/outcome.h"
#include "common/scenario.h"
#include "episode/episode.h"
#include "sim/orchard.h"

namespace pomona {

class Renderer;

struct PickResult {
  int fruit_id = 0;
  FruitOutcome outcome = FruitOutcome::kNotDetected;
  std::string detail;
  bool detached = false;
  bool in_bin = false;
  double max_branch_impulse = 0.0;  // N s, the hardest step of contact with wood during its picks
  double sim_time_s = 0.0;          // simulated time its picks took
  std::string detach_cause;         // pull | twist | bend when detached
  int fingers_in_contact = 0;       // after closing
  int attempts = 0;                 // tries aimed at it
  std::map<std::string, double> phase_s;  // simulated s by phase: view, transit, approach, close, ...
  nlohmann::json ToJson() const;
};

struct PickRun {
  std::vector<PickResult> fruit;  // in the order asked for
  EpisodeResult episode;          // the episode the picks were part of
};

// Picks `fruit` (indices into Orchard::fruits; empty: every fruit within reach) of `orchard`
// (GenerateOrchard(s.orchard, s.seed) for the scenario's own). Throws std::invalid_argument for
// an index out of range.
PickRun PlannedPick(const Scenario& s, Orchard orchard, const std::vector<int>& fruit, Renderer& renderer,
                    const EpisodeOptions& options = {});

}  // namespace pomona
