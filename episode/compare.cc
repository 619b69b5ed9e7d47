#include "episode/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "common/rng.h"
#include "episode/plan_bench.h"

namespace pomona {
namespace {

constexpr int kResamples = 2000;

// One paired episode: per fruit (in id order) whether each run harvested it and its cycle time.
struct Pair {
  std::vector<bool> base, next;
  std::vector<double> base_cycle, next_cycle;  // harvested fruit only
};

std::pair<double, double> Percentiles95(const std::vector<double>& v) { return {Percentile(v, 0.025), Percentile(v, 0.975)}; }

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

}  // namespace

double McNemarExactP(int b, int c) {
  const int n = b + c;
  if (n == 0) return 1.0;
  const int k = std::min(b, c);
  double tail = 0.0;  // P(X <= k), X ~ Binomial(n, 1/2)
  for (int i = 0; i <= k; ++i) {
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) - n * std::log(2.0));
  }
  return std::min(1.0, 2.0 * tail);
}

Comparison Compare(const std::vector<EpisodeResult>& base, const std::vector<EpisodeResult>& next) {
  std::map<std::uint64_t, const EpisodeResult*> by_seed;
  for (const EpisodeResult& e : next) by_seed[e.seed] = &e;
  if (base.size() != next.size()) {
    throw std::invalid_argument("the runs have " + std::to_string(base.size()) + " and " + std::to_string(next.size()) +
                                " episodes: not the same episodes");
  }
  Comparison c;
  std::vector<Pair> pairs;
  std::map<std::string, std::pair<int, int>> outcomes;
  for (FruitOutcome o : EnumValues<FruitOutcome>()) outcomes[ToString(o)] = {0, 0};
  for (const EpisodeResult& b : base) {
    const auto it = by_seed.find(b.seed);
    if (it == by_seed.end()) {
      throw std::invalid_argument("episode " + std::to_string(b.episode) + " (seed " + std::to_string(b.seed) +
                                  ") of BASE is not in NEW: the runs are of different episode seeds");
    }
    const EpisodeResult& n = *it->second;
    if (b.status != EpisodeStatus::kOk || n.status != EpisodeStatus::kOk) {
      ++c.episodes_left_out;
      continue;
    }
    std::map<int, const FruitRecord*> fruit;
    for (const FruitRecord& f : n.fruits) fruit[f.id] = &f;
    bool same = fruit.size() == b.fruits.size();
    Pair p;
    for (const FruitRecord& f : b.fruits) {
      const auto g = fruit.find(f.id);
      if (g == fruit.end()) {
        same = false;
        break;
      }
      const bool hb = f.outcome == FruitOutcome::kHarvested, hn = g->second->outcome == FruitOutcome::kHarvested;
      p.base.push_back(hb);
      p.next.push_back(hn);
      if (hb) p.base_cycle.push_back(f.cycle_time_s);
      if (hn) p.next_cycle.push_back(g->second->cycle_time_s);
      c.base_only += hb && !hn;
      c.new_only += hn && !hb;
      ++outcomes[ToString(f.outcome)].first;
      ++outcomes[ToString(g->second->outcome)].second;
    }
    if (!same) {
      throw std::invalid_argument("episode seed " + std::to_string(b.seed) +
                                  ": the runs' fruit differ (runs of different orchards or scenarios)");
    }
    pairs.push_back(std::move(p));
  }
  c.outcomes = outcomes;
  c.episodes = static_cast<int>(pairs.size());

  // Sums over a multiset of episodes (indices into pairs).
  struct Sums {
    int fruit = 0, hb = 0, hn = 0;
    std::vector<double> cb, cn;
  };
  auto sums = [&](const std::vector<size_t>& episodes) {
    Sums s;
    for (size_t k : episodes) {
      const Pair& p = pairs[k];
      s.fruit += static_cast<int>(p.base.size());
      s.hb += static_cast<int>(std::count(p.base.begin(), p.base.end(), true));
      s.hn += static_cast<int>(std::count(p.next.begin(), p.next.end(), true));
      s.cb.insert(s.cb.end(), p.base_cycle.begin(), p.base_cycle.end());
      s.cn.insert(s.cn.end(), p.next_cycle.begin(), p.next_cycle.end());
    }
    return s;
  };
  std::vector<size_t> all(pairs.size());
  for (size_t k = 0; k < all.size(); ++k) all[k] = k;
  const Sums s = sums(all);
  c.fruits = s.fruit;
  c.base_harvested = s.hb;
  c.new_harvested = s.hn;
  c.base_rate = s.fruit ? static_cast<double>(s.hb) / s.fruit : 0.0;
  c.new_rate = s.fruit ? static_cast<double>(s.hn) / s.fruit : 0.0;
  c.diff = c.new_rate - c.base_rate;
  c.base_cycle_s = Mean(s.cb);
  c.new_cycle_s = Mean(s.cn);
  c.has_cycle = !s.cb.empty() && !s.cn.empty();
  c.cycle_diff_s = c.has_cycle ? c.new_cycle_s - c.base_cycle_s : 0.0;
  c.mcnemar_p = McNemarExactP(c.base_only, c.new_only);
  if (!pairs.empty()) {
    Rng rng(1, "paired_bootstrap");
    std::vector<double> diffs, cycles;
    std::vector<size_t> draw(pairs.size());
    for (int r = 0; r < kResamples; ++r) {
      for (size_t& k : draw) k = static_cast<size_t>(rng.UniformInt(0, static_cast<int>(pairs.size()) - 1));
      const Sums d = sums(draw);
      diffs.push_back(d.fruit ? static_cast<double>(d.hn - d.hb) / d.fruit : 0.0);
      if (!d.cb.empty() && !d.cn.empty()) cycles.push_back(Mean(d.cn) - Mean(d.cb));
    }
    std::tie(c.diff_lo, c.diff_hi) = Percentiles95(diffs);
    if (c.has_cycle && !cycles.empty()) std::tie(c.cycle_lo_s, c.cycle_hi_s) = Percentiles95(cycles);
  }
  if (c.mcnemar_p < 0.05 && c.diff_lo > 0.0) c.verdict = Comparison::Verdict::kBetter;
  if (c.mcnemar_p < 0.05 && c.diff_hi < 0.0) c.verdict = Comparison::Verdict::kWorse;
  return c;
}

std::string Comparison::VerdictLine(const std::string& next) const {
  switch (verdict) {
    case Verdict::kBetter:
      return next + " is better at 95 %";
    case Verdict::kWorse:
      return next + " is worse at 95 %";
    default:
      return next + " is not distinguishable at 95 %";
  }
}

nlohmann::json Comparison::ToJson() const {
  nlohmann::json o = nlohmann::json::object();
  for (const auto& [name, counts] : outcomes) o[name] = {{"base", counts.first}, {"new", counts.second}};
  const char* v = verdict == Verdict::kBetter ? "better" : verdict == Verdict::kWorse ? "worse" : "not_distinguishable";
  return {{"episodes", episodes},
          {"episodes_left_out", episodes_left_out},
          {"fruits", fruits},
          {"success_rate", {{"base", base_rate}, {"new", new_rate}}},
          {"harvested", {{"base", base_harvested}, {"new", new_harvested}}},
          {"difference", diff},
          {"difference_ci95", {diff_lo, diff_hi}},
          {"discordant", {{"base_only", base_only}, {"new_only", new_only}}},
          {"mcnemar_p", mcnemar_p},
          {"outcomes", o},
          {"cycle_time_s", {{"base", base_cycle_s}, {"new", new_cycle_s}}},
          {"cycle_time_difference_s", has_cycle ? nlohmann::json(cycle_diff_s) : nlohmann::json()},
          {"cycle_time_difference_ci95_s",
           has_cycle ? nlohmann::json({cycle_lo_s, cycle_hi_s}) : nlohmann::json()},
          {"verdict", v}};
}

std::string Comparison::Markdown(const std::string& base, const std::string& next) const {
  std::ostringstream o;
  char line[512];
  o << "## " << next << " against " << base << "\n\n";
  std::snprintf(line, sizeof line, "%d paired episodes (%d left out: failed in a run), %d paired fruit.\n\n",
                episodes, episodes_left_out, fruits);
  o << line;
  o << "| | BASE | NEW | NEW - BASE |\n|---|---|---|---|\n";
  std::snprintf(line, sizeof line, "| success rate | %.1f %% (%d) | %.1f %% (%d) | %+.1f points (95 %%: %+.1f to %+.1f) |\n",
                100 * base_rate, base_harvested, 100 * new_rate, new_harvested, 100 * diff, 100 * diff_lo,
                100 * diff_hi);
  o << line;
  if (has_cycle) {
    std::snprintf(line, sizeof line,
                  "| cycle time (mean, harvested) | %.2f s | %.2f s | %+.2f s (95 %%: %+.2f to %+.2f) |\n", base_cycle_s,
                  new_cycle_s, cycle_diff_s, cycle_lo_s, cycle_hi_s);
  } else {
    std::snprintf(line, sizeof line, "| cycle time (mean, harvested) | %s | %s | none harvested in a run |\n",
                  base_harvested ? (std::to_string(base_cycle_s).substr(0, 4) + " s").c_str() : "-",
                  new_harvested ? (std::to_string(new_cycle_s).substr(0, 4) + " s").c_str() : "-");
  }
  o << line;
  for (const auto& [name, counts] : outcomes) {
    if (counts.first == 0 && counts.second == 0) continue;
    std::snprintf(line, sizeof line, "| %s | %d | %d | %+d |\n", name.c_str(), counts.first, counts.second,
                  counts.second - counts.first);
    o << line;
  }
  std::snprintf(line, sizeof line,
                "\nMcNemar's exact test: %d fruit harvested by BASE alone, %d by NEW alone, p = %.3g.\n\n", base_only,
                new_only, mcnemar_p);
  o << line;
  o << "**Verdict: " << VerdictLine(next) << ".**\n";
  return o.str();
}

}  // namespace pomona
