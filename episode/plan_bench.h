#pragma once

// `pomona plan-bench`'s queries: seeded pre-grasp poses of fruit within the arm's reach (along
// each fruit's ground-truth approach), planned from home against the orchard's true obstacles by
// each named OMPL planner, with success, time, path length, clearance and duration.

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/scenario.h"

namespace pomona {

struct PlannerStats {
  int queries = 0, ik_feasible = 0, solved = 0;
  std::map<std::string, int> statuses;  // PlanStatus names (and no_ik, goal_in_collision)
  std::vector<double> times, joint_lengths, tool_lengths, clearances, durations;  // solved queries
};

struct PlanBenchOptions {
  std::vector<std::string> planners = {"RRTConnect"};
  int queries = 50;
  double time_limit_s = 0.0;  // per query; 0: planner.time_limit_s
  int max_iterations = 0;     // per query; 0: planner.max_iterations
  std::function<void(int done, int total)> progress;
};

struct PlanBenchResult {
  std::map<std::string, PlannerStats> stats;  // by planner
  nlohmann::json json;                        // results.json
  std::string table;                          // results.md
};

// The q-quantile (0 - 1) of v, the nearest sample; 0 for none.
double Percentile(std::vector<double> v, double q);

// Throws std::invalid_argument for an unknown planner, no fruit in reach, or a home
// configuration that collides.
PlanBenchResult RunPlanBench(const Scenario& s, const PlanBenchOptions& options);

}  // namespace pomona
