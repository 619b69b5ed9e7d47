#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common/atomic_file.h"
#include "common/rng.h"
#include "planning/motion_planner.h"
#include "planning/trajectory_timing.h"
#include "planning/urdf_loader.h"
#include "sim/camera_rig.h"
#include "sim/labels.h"
#include "sim/orchard_generator.h"
#include "tools/commands.h"
#include "tools/oracle_pick.h"
#include "tools/progress.h"
#include "tools/scenario_args.h"
#include "tools/scene_points.h"

namespace pomona {
namespace {

struct Query {
  int fruit = 0;
  Eigen::Isometry3d X_BT;  // pre-grasp flange pose
  std::vector<AllowedRegion> allowed;  // the fruit, its stem and spur
};

struct PlannerStats {
  int queries = 0, ik_feasible = 0, solved = 0;
  std::map<std::string, int> statuses;
  std::vector<double> times, joint_lengths, tool_lengths, clearances, durations;
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}
double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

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
    for (std::string n; std::getline(list, n, ',');) {
      const auto& known = MotionPlanner::PlannerNames();
      if (std::find(known.begin(), known.end(), n) == known.end()) {
        throw std::invalid_argument("--planners: unknown planner '" + n + "'");
      }
      names.push_back(n);
    }
    if (names.empty()) throw std::invalid_argument("--planners: no planner named");
    std::filesystem::create_directories(opts->out);
    MotionPlanner::Seed(s.seed);

    const Orchard orchard = GenerateOrchard(s.orchard, s.seed);
    const Eigen::Isometry3d X_WB = ArmBasePose(s);
    const Eigen::Isometry3d X_BW = X_WB.inverse();
    const RobotModel model = LoadUrdfFile(Ur5UrdfPath());
    const Ur5Ik ik;
    CollisionWorld world(model, s.planner.padding_m, "tool0", s.gripper.open_angle_rad);
    world.AddRobotSurroundings(RobotBaseShapes(X_WB.translation().z(), MastMount(s)), X_WB.translation().z());
    const std::vector<Eigen::Vector3d> points =
        ObstaclePointsInBase(orchard, X_WB, 0.5 * s.map.resolution);
    const MotionPlanner planner(world, ik);
    const Eigen::VectorXd home = HomeConfiguration(ik);
    const Vector6d start = home;
    world.SetObstaclePoints(points, s.map.resolution);
    if (!world.IsValid(start)) {
      throw std::invalid_argument("the home configuration collides (" + world.Explain(start) +
                                  "): move the robot (robot.row_distance_m)");
    }
    Eigen::VectorXd vmax(6);
    for (int k = 0; k < 6; ++k) vmax[k] = M_PI;  // UR5: 180 deg/s and 180 deg/s^2 (FACTS)

    // Seeded queries: fruit within the arm's reach, pre-grasp along the ground-truth approach.
    const std::vector<int> candidates = FruitIndicesWithinReach(orchard, s.robot);
    if (candidates.empty()) throw std::invalid_argument("no fruit within the arm's reach in this scenario");
    Rng rng(s.seed, "plan_bench");
    std::vector<Query> queries;
    for (int q = 0; q < opts->queries; ++q) {
      const Fruit& f = orchard.fruits[candidates[rng.UniformInt(0, static_cast<int>(candidates.size()) - 1)]];
      const GraspLabel g = GroundTruthGrasp(orchard, f.centre, f.radius, BaseCameraPose(s));
      const PickPoses poses = PickPosesFor(X_BW * f.centre, X_BW.linear() * g.approach_world, f.radius,
                                           VoxelMargin(s.map.resolution, s.planner.padding_m));
      Query query;
      query.fruit = f.id;
      query.X_BT = poses.pre_grasp;
      query.allowed = poses.allowed;
      queries.push_back(query);
    }

    PlannerOptions base_options = PlannerOptions::From(s.planner);
    if (opts->time_limit_s > 0) base_options.time_limit_s = opts->time_limit_s;
    if (opts->max_iterations > 0) base_options.max_iterations = opts->max_iterations;
    std::map<std::string, PlannerStats> stats;
    ProgressBar bar("plan-bench", "queries");
    for (size_t qi = 0; qi < queries.size(); ++qi) {
      const Query& query = queries[qi];
      world.SetObstaclePoints(points, s.map.resolution, query.allowed);
      // A query counts as IK-feasible when its pre-grasp pose has a collision-free IK solution
      // (goal_in_collision ones are the orchard's fault, not the planner's; they are counted).
      bool feasible = false;
      for (const Vector6d& q : ik.Solve(query.X_BT, start)) feasible = feasible || world.IsValid(q);
      for (const std::string& name : names) {
        PlannerStats& st = stats[name];
        ++st.queries;
        if (!feasible) {
          ++st.statuses[ik.Solve(query.X_BT, start).empty() ? "no_ik" : "goal_in_collision"];
          continue;
        }
        ++st.ik_feasible;
        PlannerOptions o = base_options;
        o.name = name;
        const PlanResult r = planner.PlanToPose(start, query.X_BT, o);
        ++st.statuses[ToString(r.status)];
        if (!r.ok()) continue;
        ++st.solved;
        st.times.push_back(r.planning_time_s);
        double joint = 0.0, tool = 0.0, clearance = 1e9;
        std::vector<Eigen::VectorXd> waypoints;
        for (size_t i = 0; i < r.path.size(); ++i) {
          waypoints.push_back(r.path[i]);
          clearance = std::min(clearance, world.Clearance(r.path[i]));
          if (i == 0) continue;
          joint += (r.path[i] - r.path[i - 1]).norm();
          tool += (ik.Forward(r.path[i]).translation() - ik.Forward(r.path[i - 1]).translation()).norm();
        }
        st.joint_lengths.push_back(joint);
        st.tool_lengths.push_back(tool);
        st.clearances.push_back(clearance);
        st.durations.push_back(TimeOptimalTrajectory(waypoints, vmax, vmax).duration());
      }
      bar.Update(static_cast<int>(qi + 1), static_cast<int>(queries.size()));
    }
    bar.Finish();

    nlohmann::json planners = nlohmann::json::object();
    std::ostringstream md;
    md << "| planner | success | time median (ms) | time p95 (ms) | path (rad) | tool path (m) | "
          "min clearance (m) | duration (s) |\n|---|---|---|---|---|---|---|---|\n";
    for (const std::string& name : names) {
      const PlannerStats& st = stats[name];
      const double rate = st.ik_feasible > 0 ? static_cast<double>(st.solved) / st.ik_feasible : 0.0;
      const double min_clearance =
          st.clearances.empty() ? 0.0 : *std::min_element(st.clearances.begin(), st.clearances.end());
      planners[name] = {{"queries", st.queries},
                        {"ik_feasible", st.ik_feasible},
                        {"solved", st.solved},
                        {"success_rate", rate},
                        {"time_median_s", Percentile(st.times, 0.5)},
                        {"time_p95_s", Percentile(st.times, 0.95)},
                        {"path_length_joint", Mean(st.joint_lengths)},
                        {"path_length_tool_m", Mean(st.tool_lengths)},
                        {"min_clearance_m", min_clearance},
                        {"duration_s", Mean(st.durations)},
                        {"statuses", st.statuses}};
      char line[512];
      std::snprintf(line, sizeof(line), "| %s | %d / %d (%.0f %%) | %.1f | %.1f | %.2f | %.2f | %.3f | %.2f |\n",
                    name.c_str(), st.solved, st.ik_feasible, 100.0 * rate,
                    1000.0 * Percentile(st.times, 0.5), 1000.0 * Percentile(st.times, 0.95),
                    Mean(st.joint_lengths), Mean(st.tool_lengths), min_clearance, Mean(st.durations));
      md << line;
    }
    const std::filesystem::path dir(opts->out);
    const nlohmann::json results = {{"planners", planners},
                                    {"seed", s.seed},
                                    {"scenario", s.name},
                                    {"queries", opts->queries},
                                    {"map_resolution_m", s.map.resolution},
                                    {"obstacle_voxels", world.occupied_voxels()}};
    WriteFileAtomic((dir / "results.json").string(), results.dump(1) + "\n");
    WriteFileAtomic((dir / "results.md").string(), md.str());
    PlotTimes(names, stats, (dir / "times.png").string());
    std::printf("%s", md.str().c_str());
    std::printf("wrote    %s/{results.json,results.md,times.png}\n", opts->out.c_str());
    code = 0;
  });
}

}  // namespace pomona
