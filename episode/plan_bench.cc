#include "episode/plan_bench.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "common/rng.h"
#include "episode/scene.h"
#include "episode/scene_points.h"
#include "planning/collision_world.h"
#include "planning/motion_planner.h"
#include "planning/pick_geometry.h"
#include "planning/trajectory_timing.h"
#include "planning/urdf_loader.h"
#include "sim/camera_rig.h"
#include "sim/labels.h"
#include "sim/orchard_generator.h"

namespace pomona {
namespace {

struct Query {
  int fruit = 0;
  Eigen::Isometry3d X_BT;  // pre-grasp flange pose
  std::vector<AllowedRegion> allowed;  // the fruit, its stem and spur
};

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

}  // namespace

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

PlanBenchResult RunPlanBench(const Scenario& s, const PlanBenchOptions& options) {
  const auto& known = MotionPlanner::PlannerNames();
  for (const std::string& n : options.planners) {
    if (std::find(known.begin(), known.end(), n) == known.end()) {
      throw std::invalid_argument("--planners: unknown planner '" + n + "'");
    }
  }
  if (options.planners.empty()) throw std::invalid_argument("--planners: no planner named");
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
  const std::vector<int> candidates = FruitIndicesWithinReach(orchard, s);
  if (candidates.empty()) throw std::invalid_argument("no fruit within the arm's reach in this scenario");
  Rng rng(s.seed, "plan_bench");
  std::vector<Query> queries;
  for (int q = 0; q < options.queries; ++q) {
    const Fruit& f = orchard.fruits[candidates[rng.UniformInt(0, static_cast<int>(candidates.size()) - 1)]];
    const GraspLabel g = GroundTruthGrasp(orchard, f.centre, f.radius, BaseCameraPose(s));
    const PickPoses poses = PickPosesFor(X_BW * f.centre, X_BW.linear() * g.approach_W, f.radius,
                                         VoxelMargin(s.map.resolution, s.planner.padding_m));
    Query query;
    query.fruit = f.id;
    query.X_BT = poses.pre_grasp;
    query.allowed = poses.allowed;
    queries.push_back(query);
  }

  PlannerOptions base_options = PlannerOptions::From(s.planner);
  if (options.time_limit_s > 0) base_options.time_limit_s = options.time_limit_s;
  if (options.max_iterations > 0) base_options.max_iterations = options.max_iterations;
  PlanBenchResult out;
  std::map<std::string, PlannerStats>& stats = out.stats;
  for (size_t qi = 0; qi < queries.size(); ++qi) {
    const Query& query = queries[qi];
    world.SetObstaclePoints(points, s.map.resolution, query.allowed);
    // A query counts as IK-feasible when its pre-grasp pose has a collision-free IK solution
    // (goal_in_collision ones are the orchard's fault, not the planner's; they are counted).
    bool feasible = false;
    for (const Vector6d& q : ik.Solve(query.X_BT, start)) feasible = feasible || world.IsValid(q);
    for (const std::string& name : options.planners) {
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
    if (options.progress) options.progress(static_cast<int>(qi + 1), static_cast<int>(queries.size()));
  }

  nlohmann::json planners = nlohmann::json::object();
  std::ostringstream md;
  md << "| planner | success | time median (ms) | time p95 (ms) | path (rad) | tool path (m) | "
        "min clearance (m) | duration (s) |\n|---|---|---|---|---|---|---|---|\n";
  for (const std::string& name : options.planners) {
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
  out.json = {{"planners", planners},
              {"seed", s.seed},
              {"scenario", s.name},
              {"queries", options.queries},
              {"map_resolution_m", s.map.resolution},
              {"obstacle_voxels", world.occupied_voxels()}};
  out.table = md.str();
  return out;
}

}  // namespace pomona
