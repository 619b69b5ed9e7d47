#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common/atomic_file.h"
#include "episode/plan_bench.h"
#include "tools/commands.h"
#include "tools/progress.h"
#include "tools/scenario_args.h"

namespace pomona {
namespace {

// Planning times per planner on a log axis, one dot per solved query, the median as a bar.
void PlotTimes(const std::vector<std::string>& names, const std::map<std::string, PlannerStats>& stats,
               const std::string& path) {
  const int row = 46, left = 150, width = 560;
  cv::Mat img(60 + row * static_cast<int>(names.size()), left + width + 30, CV_8UC3, cv::Scalar(255, 255, 255));
  const double lo = std::log10(1e-4), hi = std::log10(10.0);
  auto x_of = [&](double t) {
    return left + static_cast<int>(width * (std::log10(std::max(t, 1e-4)) - lo) / (hi - lo));
  };
  for (int d = -4; d <= 1; ++d) {
    const int x = x_of(std::pow(10.0, d));
    cv::line(img, {x, 20}, {x, img.rows - 30}, cv::Scalar(220, 220, 220));
    std::ostringstream label;
    label << std::pow(10.0, d) << " s";
    cv::putText(img, label.str(), {x - 20, img.rows - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60));
  }
  for (size_t i = 0; i < names.size(); ++i) {
    const int y = 40 + row * static_cast<int>(i);
    cv::putText(img, names[i], {10, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
    const PlannerStats& s = stats.at(names[i]);
    for (size_t k = 0; k < s.times.size(); ++k) {
      const int jitter = static_cast<int>((k * 7919) % 17) - 8;
      cv::circle(img, {x_of(s.times[k]), y + jitter}, 3, cv::Scalar(180, 110, 40), cv::FILLED);
    }
    if (!s.times.empty()) {
      const int xm = x_of(Percentile(s.times, 0.5));
      cv::line(img, {xm, y - 14}, {xm, y + 14}, cv::Scalar(0, 0, 200), 2);
    }
  }
  cv::putText(img, "planning time per solved query (red: median)", {left, 14}, cv::FONT_HERSHEY_SIMPLEX,
              0.45, cv::Scalar(0, 0, 0));
  std::vector<uchar> buf;
  cv::imencode(".png", img, buf);
  WriteFileAtomic(path, std::string(buf.begin(), buf.end()));
}

}  // namespace

void AddPlanBenchCommand(CLI::App& app, int& code) {
  struct Options {
    ScenarioArgs scenario;
    std::string planners = "RRTConnect";
    int queries = 50;
    std::string out;
    double time_limit_s = 1.0;
    int max_iterations = 0;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "plan-bench", "Benchmark motion planners on seeded pre-grasp queries of a scenario's orchard");
  opts->scenario.AddTo(*sub);
  sub->add_option("--planners", opts->planners, "comma-separated OMPL planner names")
      ->capture_default_str();
  sub->add_option("--queries", opts->queries, "number of seeded queries")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  sub->add_option("--out", opts->out, "output folder (results.json, results.md, times.png)")->required();
  sub->add_option("--time-limit", opts->time_limit_s, "seconds per query (default: planner.time_limit_s)");
  sub->add_option("--max-iterations", opts->max_iterations,
                  "planner iterations per query (default: planner.max_iterations)");
  sub->callback([opts, &code] {
    const Scenario s = opts->scenario.Load();
    std::vector<std::string> names;
    std::stringstream list(opts->planners);
    for (std::string n; std::getline(list, n, ',');) names.push_back(n);
    std::filesystem::create_directories(opts->out);
    PlanBenchOptions bench;
    bench.planners = names;
    bench.queries = opts->queries;
    bench.time_limit_s = opts->time_limit_s;
    bench.max_iterations = opts->max_iterations;
    ProgressBar bar("plan-bench", "queries");
    bench.progress = [&bar](int done, int total) { bar.Update(done, total); };
    const PlanBenchResult r = RunPlanBench(s, bench);
    bar.Finish();
    const std::filesystem::path dir(opts->out);
    WriteFileAtomic((dir / "results.json").string(), r.json.dump(1) + "\n");
    WriteFileAtomic((dir / "results.md").string(), r.table);
    PlotTimes(names, r.stats, (dir / "times.png").string());
    std::printf("%s", r.table.c_str());
    std::printf("wrote    %s/{results.json,results.md,times.png}\n", opts->out.c_str());
    code = 0;
  });
}

}  // namespace pomona
