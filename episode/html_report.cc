#include "episode/html_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "episode/plan_bench.h"
#include "episode/report.h"

namespace pomona {
namespace {

const char* const kColours[] = {"#2e7d32", "#c62828", "#1565c0", "#ef6c00", "#6a1b9a", "#00838f"};
const char* Colour(size_t k) { return kColours[k % 6]; }

std::string Esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// One value per run for each category; `lo`/`hi` (optional, same shape) draw whiskers.
struct Bars {
  std::vector<std::string> categories;
  std::vector<std::vector<double>> values;  // [run][category]
  std::vector<std::vector<double>> lo, hi;
  std::vector<std::vector<std::string>> notes;  // tooltips
};

// A grouped bar chart as inline SVG: categories along x, one bar per run, y from 0 to `top`
// (the largest value when 0), y labels by `fmt`.
std::string BarChart(const Bars& b, const std::vector<std::string>& runs, const char* fmt, double top = 0.0) {
  const double W = 720, H = 240, left = 56, bottom = 48, right = 12, up = 12;
  for (const auto& v : b.values) {
    for (double x : v) top = std::max(top, x);
  }
  for (const auto& v : b.hi) {
    for (double x : v) top = std::max(top, x);
  }
  if (top <= 0.0) top = 1.0;
  const size_t n = b.categories.size(), r = std::max<size_t>(1, runs.size());
  const double slot = (W - left - right) / std::max<size_t>(1, n), bar = 0.8 * slot / r;
  auto y = [&](double v) { return up + (H - up - bottom) * (1.0 - v / top); };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " << W << " " << H << "\" width=\"" << W
    << "\" height=\"" << H << "\" role=\"img\">";
  for (int t = 0; t <= 4; ++t) {
    const double v = top * t / 4.0;
    o << "<line x1=\"" << left << "\" x2=\"" << W - right << "\" y1=\"" << y(v) << "\" y2=\"" << y(v)
      << "\" stroke=\"#ddd\"/><text x=\"" << left - 4 << "\" y=\"" << y(v) + 4
      << "\" text-anchor=\"end\" font-size=\"11\">" << Esc(Fmt(fmt, v)) << "</text>";
  }
  for (size_t c = 0; c < n; ++c) {
    const double x0 = left + c * slot + 0.1 * slot;
    for (size_t k = 0; k < runs.size(); ++k) {
      const double v = b.values[k][c], x = x0 + k * bar;
      o << "<rect x=\"" << x << "\" y=\"" << y(v) << "\" width=\"" << bar * 0.95 << "\" height=\""
        << std::max(0.0, y(0) - y(v)) << "\" fill=\"" << Colour(k) << "\"><title>" << Esc(runs[k]) << ", "
        << Esc(b.categories[c]) << ": " << Esc(Fmt(fmt, v))
        << (b.notes.empty() ? "" : " (" + Esc(b.notes[k][c]) + ")") << "</title></rect>";
      if (!b.lo.empty()) {
        const double xm = x + 0.475 * bar;
        o << "<line x1=\"" << xm << "\" x2=\"" << xm << "\" y1=\"" << y(b.lo[k][c]) << "\" y2=\"" << y(b.hi[k][c])
          << "\" stroke=\"#000\" stroke-width=\"1.5\"/>";
      }
    }
    o << "<text x=\"" << left + (c + 0.5) * slot << "\" y=\"" << H - bottom + 16
      << "\" text-anchor=\"middle\" font-size=\"11\">" << Esc(b.categories[c]) << "</text>";
  }
  o << "</svg>";
  return o.str();
}

// Runs' values binned on common edges; each bar the fraction of that run's values in the bin.
Bars Histogram(const std::vector<std::vector<double>>& values, double lo, double step, int bins, const char* label) {
  Bars b;
  for (int i = 0; i < bins; ++i) b.categories.push_back(Fmt(label, lo + i * step) + (i + 1 == bins ? "+" : ""));
  for (const auto& v : values) {
    std::vector<double> h(bins, 0.0);
    for (double x : v) h[std::clamp(static_cast<int>(std::floor((x - lo) / step)), 0, bins - 1)] += 1.0;
    for (double& c : h) c = v.empty() ? 0.0 : c / v.size();
    b.values.push_back(h);
  }
  return b;
}

// Success rate per bin of a fruit property, with Wilson whiskers and the count in the tooltip.
template <typename Key>
Bars Binned(const std::vector<HtmlRun>& runs, double lo, double step, int bins, const char* label, Key key) {
  Bars b;
  for (int i = 0; i < bins; ++i) b.categories.push_back(Fmt(label, lo + i * step));
  for (const HtmlRun& r : runs) {
    std::vector<int> n(bins, 0), h(bins, 0);
    for (const auto& [index, e] : r.folder.episodes) {
      for (const FruitRecord& f : e.fruits) {
        const int i = std::clamp(static_cast<int>(std::floor((key(f) - lo) / step)), 0, bins - 1);
        ++n[i];
        h[i] += f.outcome == FruitOutcome::kHarvested;
      }
    }
    std::vector<double> v, l, u;
    std::vector<std::string> notes;
    for (int i = 0; i < bins; ++i) {
      const auto [wl, wh] = Wilson95(h[i], n[i]);
      v.push_back(n[i] ? static_cast<double>(h[i]) / n[i] : 0.0);
      l.push_back(wl), u.push_back(wh);
      notes.push_back(std::to_string(h[i]) + " of " + std::to_string(n[i]) + " fruit");
    }
    b.values.push_back(v), b.lo.push_back(l), b.hi.push_back(u), b.notes.push_back(notes);
  }
  return b;
}

}  // namespace

std::string HtmlReport(const std::vector<HtmlRun>& runs) {
  std::vector<std::string> labels;
  std::vector<nlohmann::json> reports;
  for (const HtmlRun& r : runs) {
    labels.push_back(r.label);
    reports.push_back(HarvestReport(ParseScenario(r.folder.manifest.scenario, r.dir + "/run.json"), r.folder.Results(), 0.0));
  }
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Pomona harvest report</title>\n"
       "<style>body{font-family:sans-serif;max-width:980px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}"
       "th{background:#f3f3f3}td.l,th.l{text-align:left}code{font-size:12px}.key span{display:inline-block;"
       "width:12px;height:12px;margin:0 4px 0 14px}</style>\n</head>\n<body>\n<h1>Pomona harvest report</h1>\n";
  o << "<p class=\"key\">";
  for (size_t k = 0; k < runs.size(); ++k) o << "<span style=\"background:" << Colour(k) << "\"></span>" << Esc(labels[k]);
  o << "</p>\n<h2>Success rate</h2>\n<table>\n<tr><th class=\"l\">run</th><th class=\"l\">scenario</th><th>episodes"
       "</th><th>failed</th><th>fruit</th><th>harvested</th><th>success</th><th>Wilson 95 %</th><th>of reachable</th>"
       "<th class=\"l\">strategy / perception / planner</th></tr>\n";
  Bars rate;
  rate.categories = {"success rate"};
  for (size_t k = 0; k < runs.size(); ++k) {
    const nlohmann::json& j = reports[k];
    int failed = 0;
    for (const auto& [name, count] : j["episodes_failed"].items()) failed += count.get<int>();
    const double s = j["success_rate"].get<double>();
    const double lo = j["success_rate_wilson95"][0].get<double>(), hi = j["success_rate_wilson95"][1].get<double>();
    o << "<tr><td class=\"l\">" << Esc(labels[k]) << "</td><td class=\"l\">" << Esc(j["scenario"].get<std::string>())
      << "</td><td>" << j["episodes"] << "</td><td>" << failed << "</td><td>" << j["fruits_total"] << "</td><td>"
      << j["fruits_harvested"] << "</td><td>" << Fmt("%.1f %%", 100 * s) << "</td><td>"
      << Fmt("%.1f", 100 * lo) << " - " << Fmt("%.1f %%", 100 * hi) << "</td><td>"
      << Fmt("%.1f %%", 100 * j["success_rate_reachable"].get<double>()) << "</td><td class=\"l\">"
      << Esc(j["strategy"].get<std::string>() + " / " + j["perception"].get<std::string>() + " / " +
             j["planner"].get<std::string>())
      << "</td></tr>\n";
    rate.values.push_back({s});
    rate.lo.push_back({lo});
    rate.hi.push_back({hi});
  }
  o << "</table>\n" << BarChart(rate, labels, "%.2f", 1.0) << "\n";

  o << "<h2>Outcomes</h2>\n<p>Fraction of the fruit in reach with each outcome.</p>\n";
  Bars outcomes;
  for (FruitOutcome f : EnumValues<FruitOutcome>()) outcomes.categories.push_back(ToString(f));
  for (const nlohmann::json& j : reports) {
    std::vector<double> v;
    std::vector<std::string> notes;
    const int total = std::max(1, j["fruits_total"].get<int>());
    for (FruitOutcome f : EnumValues<FruitOutcome>()) {
      const int n = j["outcomes"][ToString(f)].get<int>();
      v.push_back(static_cast<double>(n) / total);
      notes.push_back(std::to_string(n) + " fruit");
    }
    outcomes.values.push_back(v), outcomes.notes.push_back(notes);
  }
  o << BarChart(outcomes, labels, "%.2f") << "\n";

  o << "<h2>Success by fruit</h2>\n<p>Harvested fraction with Wilson 95 % whiskers, by distance from the base camera "
       "(m), height above the ground (m) and the hidden fraction in the base camera's view.</p>\n";
  o << "<h3>Distance</h3>\n"
    << BarChart(Binned(runs, 0.5, 0.25, 7, "%.2f", [](const FruitRecord& f) { return f.distance_m; }), labels, "%.2f", 1.0);
  o << "<h3>Height</h3>\n"
    << BarChart(Binned(runs, 0.25, 0.25, 11, "%.2f", [](const FruitRecord& f) { return f.height_m; }), labels, "%.2f", 1.0);
  o << "<h3>Occlusion</h3>\n"
    << BarChart(Binned(runs, 0.0, 0.1, 10, "%.1f", [](const FruitRecord& f) { return f.hidden_fraction; }), labels,
                "%.2f", 1.0);

  std::vector<std::vector<double>> centre(runs.size()), angle(runs.size()), cycle(runs.size()), plan(runs.size());
  std::vector<std::map<std::string, double>> phases(runs.size());
  std::vector<int> harvested(runs.size(), 0);
  for (size_t k = 0; k < runs.size(); ++k) {
    for (const auto& [index, e] : runs[k].folder.episodes) {
      for (const FruitRecord& f : e.fruits) {
        if (f.detected) centre[k].push_back(f.centre_error_cm), angle[k].push_back(f.orientation_error_deg);
        if (f.outcome == FruitOutcome::kHarvested) cycle[k].push_back(f.cycle_time_s), ++harvested[k];
      }
      for (const nlohmann::json& a : e.attempts) {
        plan[k].push_back(a.value("plan_wall_time_s", 0.0));
        const nlohmann::json phase_s = a.value("phase_s", nlohmann::json::object());
        for (const auto& [phase, t] : phase_s.items()) phases[k][phase] += t.get<double>();
      }
    }
  }
  o << "<h2>Perception error</h2>\n<h3>Centre error of the detected fruit (cm)</h3>\n"
    << BarChart(Histogram(centre, 0.0, 0.25, 16, "%.2f"), labels, "%.2f");
  o << "<h3>Orientation error of the detected fruit (deg)</h3>\n"
    << BarChart(Histogram(angle, 0.0, 5.0, 12, "%.0f"), labels, "%.2f");
  o << "<h2>Cycle time</h2>\n<h3>Simulated seconds per harvested fruit</h3>\n"
    << BarChart(Histogram(cycle, 0.0, 1.0, 16, "%.0f"), labels, "%.2f");
  Bars where;
  for (const auto& p : phases) {
    for (const auto& [phase, t] : p) {
      if (std::find(where.categories.begin(), where.categories.end(), phase) == where.categories.end()) {
        where.categories.push_back(phase);
      }
    }
  }
  for (size_t k = 0; k < runs.size(); ++k) {
    std::vector<double> v;
    for (const std::string& phase : where.categories) v.push_back(phases[k][phase] / std::max(1, harvested[k]));
    where.values.push_back(v);
  }
  o << "<h3>Where it goes: simulated seconds per harvested fruit, by phase (every attempt's)</h3>\n"
    << BarChart(where, labels, "%.1f");
  o << "<h2>Planning</h2>\n<p>Wall-clock seconds of motion planning per pick attempt:";
  for (size_t k = 0; k < runs.size(); ++k) {
    o << " " << Esc(labels[k]) << " median " << Fmt("%.3f", Percentile(plan[k], 0.5)) << ", 95th percentile "
      << Fmt("%.3f", Percentile(plan[k], 0.95)) << " over " << plan[k].size() << " attempts;";
  }
  o << "</p>\n" << BarChart(Histogram(plan, 0.0, 0.1, 15, "%.1f"), labels, "%.2f");

  o << "<h2>Episodes</h2>\n<p>Replay one with the command in its row (the run folder's scenario.yaml is the scenario "
       "as run).</p>\n";
  for (size_t k = 0; k < runs.size(); ++k) {
    o << "<h3>" << Esc(labels[k]) << "</h3>\n<table>\n<tr><th>episode</th><th>seed</th><th class=\"l\">status</th>"
         "<th>fruit</th><th>harvested</th><th>simulated s</th><th class=\"l\">replay</th><th class=\"l\">recording</th>"
         "</tr>\n";
    for (const auto& [index, e] : runs[k].folder.episodes) {
      int h = 0;
      for (const FruitRecord& f : e.fruits) h += f.outcome == FruitOutcome::kHarvested;
      o << "<tr><td>" << index << "</td><td>" << e.seed << "</td><td class=\"l\">" << ToString(e.status)
        << (e.reason.empty() ? "" : ": " + Esc(e.reason)) << "</td><td>" << e.fruits.size() << "</td><td>" << h
        << "</td><td>" << Fmt("%.0f", e.sim_time_s) << "</td><td class=\"l\"><code>pomona run " << Esc(runs[k].dir)
        << "/scenario.yaml --seed " << e.seed << " --episodes 1 --record replay</code></td><td class=\"l\">";
      if (!runs[k].record_link.empty()) {
        const std::string stem = runs[k].record_link + "/episode_" + std::to_string(index);
        o << "<a href=\"" << Esc(stem) << ".mp4\">video</a> <a href=\"" << Esc(stem)
          << "_base_view.png\"><img src=\"" << Esc(stem) << "_base_view.png\" height=\"48\" alt=\"base view\"></a>";
      }
      o << "</td></tr>\n";
    }
    o << "</table>\n";
  }
  o << "</body>\n</html>\n";
  return o.str();
}

}  // namespace pomona
