#include "episode/pick.h"

#include <stdexcept>

#include "episode/judge.h"

namespace pomona {

nlohmann::json PickResult::ToJson() const {
  return {{"fruit", fruit_id},
          {"outcome", ToString(outcome)},
          {"detail", detail},
          {"detached", detached},
          {"in_bin", in_bin},
          {"max_branch_impulse", max_branch_impulse},
          {"sim_time_s", sim_time_s},
          {"detach_cause", detach_cause},
          {"fingers_in_contact", fingers_in_contact},
          {"attempts", attempts},
          {"phase_s", phase_s}};
}

PickRun PlannedPick(const Scenario& s, Orchard orchard, const std::vector<int>& fruit, Renderer& renderer,
                    const EpisodeOptions& options) {
  for (int i : fruit) {
    if (i < 0 || i >= static_cast<int>(orchard.fruits.size())) {
      throw std::invalid_argument("fruit index " + std::to_string(i) + " is out of range (the orchard has " +
                                  std::to_string(orchard.fruits.size()) + " fruit)");
    }
  }
  EpisodeOptions o = options;
  o.fruit = fruit.empty() ? FruitIndicesWithinReach(orchard, s) : fruit;
  PickLog log;
  PickRun run;
  run.episode = RunEpisodeOn(s, 0, std::move(orchard), renderer, o, &log);
  for (size_t k = 0; k < o.fruit.size(); ++k) {
    const FruitRecord& r = run.episode.fruits[k];
    PickResult p;
    p.fruit_id = r.id;
    p.outcome = r.outcome;
    p.detail = r.detail;
    p.detached = r.detached;
    p.in_bin = r.in_bin;
    p.detach_cause = r.detach_cause;
    const auto picks = log.fruit.find(o.fruit[k]);
    if (picks != log.fruit.end()) {
      p.max_branch_impulse = picks->second.max_wood_impulse;
      p.sim_time_s = picks->second.pick_time_s;
      p.fingers_in_contact = picks->second.fingers_in_contact;
      p.attempts = picks->second.attempts;
      p.phase_s = picks->second.phase_s;
    }
    run.fruit.push_back(p);
  }
  return run;
}

}  // namespace pomona
