#pragma once

// Paired comparison of two runs of the same episodes (the same scenario's orchard sections, by
// episode seed), fruit by fruit: is NEW's success rate better than BASE's, and by how much?
//
// - The difference in success rate (NEW - BASE, harvested over the paired fruit) with a paired
//   bootstrap 95 % interval: 2000 resamplings of the episodes with replacement, each taking both
//   runs' fruit of the episodes drawn (fixed seed: a comparison is reproducible).
// - McNemar's exact test on the fruit harvested by one run and not the other (two-sided binomial
//   test of the discordant pairs against 1/2).
// - The verdict: better or worse when both say so at 95 % (the interval excludes 0 and McNemar's
//   p < 0.05), else not distinguishable. The bootstrap accounts for fruit of one episode being
//   alike; McNemar for the pairing; each alone is too eager in one of these.
// - Per-outcome counts and the mean cycle time of the harvested fruit, its difference with the
//   same bootstrap.
// Episodes that did not end kOk in either run are left out of both.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "episode/episode.h"

namespace pomona {

struct Comparison {
  enum class Verdict { kBetter, kWorse, kNotDistinguishable };
  int episodes = 0;          // paired episodes
  int episodes_left_out = 0;  // failed in one run or both
  int fruits = 0;            // paired fruit
  int base_harvested = 0, new_harvested = 0;
  double base_rate = 0.0, new_rate = 0.0;
  double diff = 0.0, diff_lo = 0.0, diff_hi = 0.0;  // NEW - BASE and its 95 % interval
  int base_only = 0, new_only = 0;                  // harvested by that run alone
  double mcnemar_p = 1.0;
  std::map<std::string, std::pair<int, int>> outcomes;  // outcome name: BASE, NEW counts
  double base_cycle_s = 0.0, new_cycle_s = 0.0;         // mean over harvested fruit
  bool has_cycle = false;  // both runs harvested some fruit; else no cycle-time difference
  double cycle_diff_s = 0.0, cycle_lo_s = 0.0, cycle_hi_s = 0.0;
  Verdict verdict = Verdict::kNotDistinguishable;

  nlohmann::json ToJson() const;
  // A Markdown summary naming the runs by `base` and `next`, ending in the one-line verdict.
  std::string Markdown(const std::string& base, const std::string& next) const;
  std::string VerdictLine(const std::string& next) const;
};

// Pairs `base` and `next` by episode seed and fruit id. Throws std::invalid_argument when their
// episode seeds differ, or an episode's fruit do (another scenario's orchard).
Comparison Compare(const std::vector<EpisodeResult>& base, const std::vector<EpisodeResult>& next);

// McNemar's exact two-sided p for b and c discordant pairs.
double McNemarExactP(int b, int c);

}  // namespace pomona
