#include "episode/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "common/rng.h"

namespace pomona {
namespace {

double Ratio(int a, int b) { return b > 0 ? static_cast<double>(a) / b : 0.0; }

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The 2.5th and 97.5th percentiles of the success rate over 2000 resamplings of the episodes
// with replacement (each resample's harvested over its fruit): how far another draw of as many
// episodes could move it. Fixed seed, so a report is reproducible.
std::pair<double, double> EpisodeBootstrap95(const std::vector<std::pair<int, int>>& harvested_of) {
  const int n = static_cast<int>(harvested_of.size());
  if (n == 0) return {0.0, 0.0};
  Rng rng(1, "episode_bootstrap");
  std::vector<double> rates;
  for (int b = 0; b < 2000; ++b) {
    int h = 0, t = 0;
    for (int i = 0; i < n; ++i) {
      const auto& [eh, et] = harvested_of[static_cast<size_t>(rng.UniformInt(0, n - 1))];
      h += eh, t += et;
    }
    rates.push_back(Ratio(h, t));
  }
  std::sort(rates.begin(), rates.end());
  return {rates[49], rates[1949]};
}

}  // namespace

std::pair<double, double> Wilson95(int k, int n) {
  if (n <= 0) return {0.0, 0.0};
  constexpr double z = 1.959963984540054;
  const double p = static_cast<double>(k) / n, z2n = z * z / n;
  const double centre = (p + 0.5 * z2n) / (1.0 + z2n);
  const double half = z * std::sqrt(p * (1.0 - p) / n + 0.25 * z2n / n) / (1.0 + z2n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

nlohmann::json HarvestReport(const Scenario& s, const std::vector<EpisodeResult>& episodes, double wall_time_s) {
  int total = 0, reachable = 0, detected = 0, harvested = 0, harvested_reachable = 0, harvested_detected = 0;
  int pre_grasp = 0, harvested_pre_grasp = 0;
  int false_positives = 0, branch_collisions = 0, leaf_contacts = 0;
  double sim_time = 0.0, sq_centre = 0.0, sq_angle = 0.0, episode_wall = 0.0;
  StageTimes stages{};
  std::vector<double> cycles;
  nlohmann::json outcomes = nlohmann::json::object();
  for (FruitOutcome o : EnumValues<FruitOutcome>()) outcomes[ToString(o)] = 0;
  nlohmann::json fruits = nlohmann::json::array();
  std::vector<std::pair<int, int>> per_episode;  // harvested, fruit
  nlohmann::json failed = nlohmann::json::object(), failed_list = nlohmann::json::array();
  for (EpisodeStatus st : EnumValues<EpisodeStatus>()) {
    if (st != EpisodeStatus::kOk) failed[ToString(st)] = 0;
  }
  for (const EpisodeResult& e : episodes) {
    if (e.status != EpisodeStatus::kOk) {  // counted apart, never in the harvest figures
      failed[ToString(e.status)] = failed[ToString(e.status)].get<int>() + 1;
      failed_list.push_back({{"episode", e.episode}, {"seed", e.seed}, {"status", ToString(e.status)}, {"reason", e.reason}});
      continue;
    }
    per_episode.emplace_back(0, static_cast<int>(e.fruits.size()));
    for (const FruitRecord& f : e.fruits) {
      ++total;
      reachable += f.reachable;
      const bool h = f.outcome == FruitOutcome::kHarvested;
      harvested += h;
      per_episode.back().first += h;
      harvested_reachable += h && f.reachable;
      pre_grasp += f.pre_grasp_reachable;
      harvested_pre_grasp += h && f.pre_grasp_reachable;
      if (f.detected) {
        ++detected;
        harvested_detected += h;
        sq_centre += f.centre_error_cm * f.centre_error_cm;
        sq_angle += f.orientation_error_deg * f.orientation_error_deg;
      }
      if (h) cycles.push_back(f.cycle_time_s);
      outcomes[ToString(f.outcome)] = outcomes[ToString(f.outcome)].get<int>() + 1;
      fruits.push_back(f.ToJson());
    }
    false_positives += e.false_positives;
    branch_collisions += e.branch_collisions;
    leaf_contacts += e.leaf_contacts;
    sim_time += e.sim_time_s;
    episode_wall += e.wall_time_s;
    for (size_t k = 0; k < kStages; ++k) stages[k] += e.wall_stage_s[k];
  }
  // The profile: each stage's wall time per counted episode.
  const double n = per_episode.empty() ? 1.0 : static_cast<double>(per_episode.size());
  for (double& t : stages) t /= n;
  double mean_cycle = 0.0;
  for (double c : cycles) mean_cycle += c / cycles.size();
  const auto [ci_lo, ci_hi] = EpisodeBootstrap95(per_episode);
  const auto [w_lo, w_hi] = Wilson95(harvested, total);
  return {{"scenario", s.name},
          {"seed", s.seed},
          {"episodes", per_episode.size()},
          {"episodes_failed", failed},
          {"failed_episodes", failed_list},
          {"strategy", ToString(s.strategy.kind)},
          {"perception", ToString(s.perception.kind)},
          {"planner", s.planner.name},
          {"map_resolution_m", s.map.resolution},
          {"fruits_total", total},
          {"fruits_reachable", reachable},
          {"fruits_pre_grasp_reachable", pre_grasp},
          {"fruits_detected", detected},
          {"fruits_harvested", harvested},
          {"success_rate", Ratio(harvested, total)},
          {"success_rate_ci95", {ci_lo, ci_hi}},
          {"success_rate_wilson95", {w_lo, w_hi}},
          {"success_rate_reachable", Ratio(harvested_reachable, reachable)},
          {"success_rate_pre_grasp_reachable", Ratio(harvested_pre_grasp, pre_grasp)},
          {"success_rate_detected", Ratio(harvested_detected, detected)},
          {"false_positives", false_positives},
          {"outcomes", outcomes},
          {"rmse_centre_cm", detected ? std::sqrt(sq_centre / detected) : 0.0},
          {"rmse_orientation_deg", detected ? std::sqrt(sq_angle / detected) : 0.0},
          {"cycle_time_s", {{"mean", mean_cycle}, {"median", Median(cycles)}}},
          {"sim_time_s", sim_time},
          {"wall_time_s", wall_time_s},
          {"wall_stage_s", StagesToJson(stages, episode_wall / n)},
          {"branch_collisions", branch_collisions},
          {"leaf_contacts", leaf_contacts},
          {"fruits", fruits}};
}

std::string SummaryTable(const nlohmann::json& r) {
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof(line), "Harvest of %s: %d episode(s), strategy %s, perception %s, planner %s\n",
                r["scenario"].get<std::string>().c_str(), r["episodes"].get<int>(),
                r["strategy"].get<std::string>().c_str(), r["perception"].get<std::string>().c_str(),
                r["planner"].get<std::string>().c_str());
  o << line;
  auto row = [&](const char* name, const std::string& value) {
    std::snprintf(line, sizeof(line), "  %-26s %s\n", name, value.c_str());
    o << line;
  };
  auto num = [](double v, const char* fmt) {
    char b[64];
    std::snprintf(b, sizeof(b), fmt, v);
    return std::string(b);
  };
  for (const nlohmann::json& f : r["failed_episodes"]) {
    row("episode failed", "episode " + std::to_string(f["episode"].get<int>()) + " (seed " +
                              std::to_string(f["seed"].get<std::uint64_t>()) + "): " + f["status"].get<std::string>() +
                              ", " + f["reason"].get<std::string>() + "; not counted");
  }
  row("fruit in reach", std::to_string(r["fruits_total"].get<int>()));
  row("reachable (true grasp)", std::to_string(r["fruits_reachable"].get<int>()) + " (pre-grasp pose alone " +
                                    std::to_string(r["fruits_pre_grasp_reachable"].get<int>()) + ", " +
                                    num(100.0 * r["success_rate_pre_grasp_reachable"].get<double>(), "%.1f %%") +
                                    " of them harvested)");
  row("detected", std::to_string(r["fruits_detected"].get<int>()));
  row("harvested", std::to_string(r["fruits_harvested"].get<int>()));
  row("success rate", num(100.0 * r["success_rate"].get<double>(), "%.1f %%") + " of all, " +
                          num(100.0 * r["success_rate_reachable"].get<double>(), "%.1f %%") + " of reachable, " +
                          num(100.0 * r["success_rate_detected"].get<double>(), "%.1f %%") + " of detected");
  if (r["episodes"].get<int>() > 1)  // one episode has no spread to show
    row("  95 % interval", num(100.0 * r["success_rate_ci95"][0].get<double>(), "%.1f - ") +
                             num(100.0 * r["success_rate_ci95"][1].get<double>(), "%.1f %% of all") +
                             " (the episodes resampled: where another draw of as many could land)");
  std::string outcomes;
  for (FruitOutcome o : EnumValues<FruitOutcome>()) {
    const char* k = ToString(o);
    const int n = r["outcomes"].value(k, 0);
    if (n > 0) outcomes += std::string(outcomes.empty() ? "" : ", ") + k + " " + std::to_string(n);
  }
  row("outcomes", outcomes);
  row("centre error (RMSE)", num(r["rmse_centre_cm"].get<double>(), "%.2f cm"));
  row("orientation error (RMSE)", num(r["rmse_orientation_deg"].get<double>(), "%.1f deg"));
  row("cycle time per fruit", "mean " + num(r["cycle_time_s"]["mean"].get<double>(), "%.1f s") + ", median " +
                                  num(r["cycle_time_s"]["median"].get<double>(), "%.1f s") + " (simulated)");
  row("branch collisions", std::to_string(r["branch_collisions"].get<int>()));
  row("leaf contact steps", std::to_string(r["leaf_contacts"].get<int>()));
  row("time", num(r["sim_time_s"].get<double>(), "%.0f s simulated, ") +
                  num(r["wall_time_s"].get<double>(), "%.0f s wall"));
  if (r.contains("wall_stage_s")) {  // reports written before the profile have none
    const nlohmann::json& w = r["wall_stage_s"];
    std::string stages;
    for (const std::string& name : EnumNameList<Stage>()) {
      stages += (stages.empty() ? "" : ", ") + name + " " + num(w.value(name, 0.0), "%.2f s");
    }
    row("wall time per episode", stages + ", other " + num(w.value("other", 0.0), "%.2f s"));
  }
  return o.str();
}

Expectation ParseExpectation(const std::string& text) {
  Expectation e;
  e.text = text;
  size_t at = text.find(">=");
  if (at == std::string::npos) {
    at = text.find("<=");
    e.at_least = false;
  }
  if (at == std::string::npos || at == 0) {
    throw std::invalid_argument("--expect '" + text + "': expected KEY>=VALUE or KEY<=VALUE");
  }
  e.key = text.substr(0, at);
  const std::string value = text.substr(at + 2);
  char* end = nullptr;
  e.value = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(e.value)) {
    throw std::invalid_argument("--expect '" + text + "': '" + value + "' is not a number");
  }
  return e;
}

double ReportValue(const nlohmann::json& report, const std::string& key) {
  const nlohmann::json* node = &report;
  std::stringstream path(key);
  std::string part;
  while (std::getline(path, part, '.')) {
    if (!node->is_object() || !node->contains(part)) {
      throw std::invalid_argument("--expect: the report has no key '" + key + "'");
    }
    node = &(*node)[part];
  }
  if (!node->is_number()) throw std::invalid_argument("--expect: report key '" + key + "' is not a number");
  return node->get<double>();
}

}  // namespace pomona
