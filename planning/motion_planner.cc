#include "planning/motion_planner.h"

#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "common/profile.h"
#include "common/rng.h"

namespace pomona {
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

constexpr double kCheckStep = 0.02;  // rad between collision checks along a motion
constexpr double kMaxJump = 0.2;     // rad between consecutive Cartesian waypoints

ob::PlannerPtr MakePlanner(const std::string& name, const ob::SpaceInformationPtr& si) {
  static const std::map<std::string, std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&)>>
      factory = {
          {"RRTConnect", [](auto si) { return std::make_shared<og::RRTConnect>(si); }},
          {"RRT", [](auto si) { return std::make_shared<og::RRT>(si); }},
          {"RRTstar", [](auto si) { return std::make_shared<og::RRTstar>(si); }},
          {"InformedRRTstar", [](auto si) { return std::make_shared<og::InformedRRTstar>(si); }},
          {"BITstar",
           [](auto si) {
             // OMPL 1.6's BIT* may prune a goal of its best solution when there are several
             // goals and then crashes publishing it (OMPL issue 949, fixed after 1.6): no pruning.
             auto p = std::make_shared<og::BITstar>(si);
             p->setPruning(false);
             return p;
           }},
          {"PRM", [](auto si) { return std::make_shared<og::PRM>(si); }},
          {"PRMstar", [](auto si) { return std::make_shared<og::PRMstar>(si); }},
          {"LazyPRMstar", [](auto si) { return std::make_shared<og::LazyPRMstar>(si); }},
          {"KPIECE1", [](auto si) { return std::make_shared<og::KPIECE1>(si); }},
          {"BKPIECE1", [](auto si) { return std::make_shared<og::BKPIECE1>(si); }},
          {"LBKPIECE1", [](auto si) { return std::make_shared<og::LBKPIECE1>(si); }},
          {"EST", [](auto si) { return std::make_shared<og::EST>(si); }},
          {"SBL", [](auto si) { return std::make_shared<og::SBL>(si); }},
      };
  const auto it = factory.find(name);
  if (it == factory.end()) throw std::invalid_argument("unknown planner '" + name + "'");
  return it->second(si);
}

Vector6d FromState(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  Vector6d q;
  for (int k = 0; k < 6; ++k) q[k] = v->values[k];
  return q;
}

void ToState(const Vector6d& q, ob::State* s) {
  auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  for (int k = 0; k < 6; ++k) v->values[k] = q[k];
}

}  // namespace

const char* ToString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kPlanned: return "planned";
    case PlanStatus::kNoIk: return "no_ik";
    case PlanStatus::kStartInCollision: return "start_in_collision";
    case PlanStatus::kGoalInCollision: return "goal_in_collision";
    case PlanStatus::kTimeout: return "timeout";
    case PlanStatus::kCartesianBlocked: return "cartesian_blocked";
  }
  return "timeout";
}

const std::vector<std::string>& MotionPlanner::PlannerNames() {
  static const std::vector<std::string> names = {
      "RRTConnect", "RRT",     "RRTstar", "InformedRRTstar", "BITstar", "PRM", "PRMstar",
      "LazyPRMstar", "KPIECE1", "BKPIECE1", "LBKPIECE1", "EST", "SBL"};
  return names;
}

void MotionPlanner::Seed(std::uint64_t seed) {
  // Once seeds have been drawn OMPL reports reseeding as an error, but reseeds all the same: the
  // random numbers made after this call are the new seed's.
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed & 0xffffffffu) | 1u);
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
}

MotionPlanner::MotionPlanner(const CollisionWorld& world, const Ur5Ik& ik)
    : world_(world), ik_(ik) {}

bool MotionPlanner::SegmentValid(const Vector6d& a, const Vector6d& b) const {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / kCheckStep)));
  for (int k = 1; k <= n; ++k) {
    if (!world_.IsValid(a + (b - a) * (static_cast<double>(k) / n))) return false;
  }
  return true;
}

PlannerOptions PlannerOptions::From(const PlannerConfig& c) {
  PlannerOptions o;
  o.name = c.name;
  o.time_limit_s = c.time_limit_s;
  o.max_iterations = c.max_iterations;
  if (c.range > 0.0) o.params["range"] = std::to_string(c.range);
  return o;
}

PlanResult MotionPlanner::PlanToPose(const Vector6d& start, const Eigen::Isometry3d& X_BT,
                                     const PlannerOptions& options) const {
  const ScopedStage stage(Stage::kPlanning);
  const std::vector<Vector6d> goals = ik_.Solve(X_BT, start);
  if (goals.empty()) {
    PlanResult r;
    r.status = PlanStatus::kNoIk;
    r.detail = "the goal pose has no IK solution within the joint limits";
    return r;
  }
  return PlanToConfigurations(start, goals, options);
}

Vector6d MotionPlanner::NearestEquivalent(const Vector6d& start, Vector6d goal) const {
  for (int k = 0; k < 6; ++k) {
    const double w = start[k] + std::remainder(goal[k] - start[k], 2.0 * M_PI);
    if (w >= world_.lower()[k] && w <= world_.upper()[k]) goal[k] = w;
  }
  return goal;
}

std::optional<Vector6d> MotionPlanner::ValidNear(const Vector6d& q) const {
  Rng rng(0, "nudge");  // the same start, the same nudge
  for (double scale : {0.2 * kNudge, 0.5 * kNudge, kNudge}) {
    for (int i = 0; i < 30; ++i) {
      Vector6d c = q;
      for (int k = 0; k < 6; ++k) c[k] = std::clamp(q[k] + rng.Uniform(-scale, scale), world_.lower()[k], world_.upper()[k]);
      if (world_.IsValid(c)) return c;
    }
  }
  return std::nullopt;
}

PlanResult MotionPlanner::PlanToConfigurations(const Vector6d& start,
                                               const std::vector<Vector6d>& goals,
                                               const PlannerOptions& options) const {
  const ScopedStage stage(Stage::kPlanning);
  PlanResult r;
  if (!world_.IsValid(start)) {
    // A start that is invalid by a hair (physics left the arm a little off where it was sent:
    // within the padding of the bin, just past a limit) is planned from a valid configuration
    // nudged at most kNudge rad per joint from it, the path beginning with the start. Without
    // this one such stop failed every later query of its episode (38 in a classical harvest).
    const std::optional<Vector6d> nudged = ValidNear(start);
    if (!nudged) {
      r.status = PlanStatus::kStartInCollision;
      r.detail = "the start configuration collides or is outside the joint limits (" + world_.Explain(start) + ")";
      return r;
    }
    r = PlanToConfigurations(*nudged, goals, options);
    if (r.ok()) r.path.insert(r.path.begin(), start);
    return r;
  }
  std::vector<Vector6d> valid;
  for (const Vector6d& goal : goals) {
    const Vector6d g = NearestEquivalent(start, goal);  // so that it lies in the search bounds
    if (!world_.IsValid(g)) continue;
    valid.push_back(g);
    // A joint with more than one turn of range can also reach its goal the other way round.
    // Search bounds are cut at start +- pi otherwise, and an obstacle in the way on the short
    // side then hides the long one; the other winding of each joint within 3 pi / 2 of the
    // start is an extra goal (the search space grows only as far as that).
    for (int k = 0; k < 6; ++k) {
      Vector6d h = g;
      h[k] += h[k] > start[k] ? -2.0 * M_PI : 2.0 * M_PI;
      if (std::abs(h[k] - start[k]) <= 1.5 * M_PI && h[k] >= world_.lower()[k] &&
          h[k] <= world_.upper()[k]) {
        valid.push_back(h);
      }
    }
  }
  r.goal_candidates = static_cast<int>(valid.size());
  if (valid.empty()) {
    r.status = goals.empty() ? PlanStatus::kNoIk : PlanStatus::kGoalInCollision;
    r.detail = "every goal configuration collides";
    if (!goals.empty()) r.detail += " (the nearest: " + world_.Explain(goals.front()) + ")";
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  // A goal straight ahead needs no planner.
  if (SegmentValid(start, valid.front())) {
    r.status = PlanStatus::kPlanned;
    r.path = {start, valid.front()};
  } else {
    auto space = std::make_shared<ob::RealVectorStateSpace>(6);
    // Within pi of the start on each joint (a +-360 deg joint would otherwise double the space
    // to search), widened to hold every goal (OMPL ignores goals outside the bounds).
    ob::RealVectorBounds bounds(6);
    for (int k = 0; k < 6; ++k) {
      double lo = start[k] - M_PI, hi = start[k] + M_PI;
      for (const Vector6d& g : valid) {
        lo = std::min(lo, g[k]);
        hi = std::max(hi, g[k]);
      }
      bounds.setLow(k, std::max(world_.lower()[k], lo));
      bounds.setHigh(k, std::min(world_.upper()[k], hi));
    }
    space->setBounds(bounds);
    space->setLongestValidSegmentFraction(kCheckStep / space->getMaximumExtent());
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([this](const ob::State* s) { return world_.IsValid(FromState(s)); });
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> s0(space);
    ToState(start, s0.get());
    pdef->addStartState(s0);
    auto goal = std::make_shared<ob::GoalStates>(si);
    for (const Vector6d& g : valid) {
      ob::ScopedState<> gs(space);
      ToState(g, gs.get());
      goal->addState(gs);
    }
    pdef->setGoal(goal);
    const ob::PlannerPtr planner = MakePlanner(options.name, si);
    for (const auto& [key, value] : options.params) {
      if (!planner->params().setParam(key, value)) {
        throw std::invalid_argument("planner " + options.name + ": cannot set '" + key + "' to '" +
                                    value + "'");
      }
    }
    planner->setProblemDefinition(pdef);
    planner->setup();
    // Atomic: the roadmap planners (PRM, PRMstar) ask the condition from two threads at once.
    std::atomic<int> iterations{0};
    const int max_iterations = options.max_iterations;
    const ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
        ob::timedPlannerTerminationCondition(options.time_limit_s),
        ob::PlannerTerminationCondition(
            [&iterations, max_iterations] { return max_iterations > 0 && ++iterations > max_iterations; }));
    const ob::PlannerStatus solved = planner->solve(ptc);
    if (solved != ob::PlannerStatus::EXACT_SOLUTION) {
      r.status = PlanStatus::kTimeout;
      r.detail = "no path within the limits";
      r.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return r;
    }
    auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
    if (options.simplify) {
      og::PathSimplifier simplifier(si);
      simplifier.reduceVertices(*path);
      simplifier.shortcutPath(*path);
    }
    for (size_t i = 0; i < path->getStateCount(); ++i) r.path.push_back(FromState(path->getState(i)));
    r.status = PlanStatus::kPlanned;
  }
  // Interpolate to the requested step.
  std::vector<Vector6d> dense{r.path.front()};
  for (size_t i = 1; i < r.path.size(); ++i) {
    const Vector6d d = r.path[i] - r.path[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.cwiseAbs().maxCoeff() / options.interpolation_step_rad)));
    for (int k = 1; k <= n; ++k) dense.push_back(r.path[i - 1] + d * (static_cast<double>(k) / n));
  }
  r.path = dense;
  r.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

PlanResult MotionPlanner::CartesianSegment(const Vector6d& start, const Eigen::Isometry3d& X_BT,
                                           double step_m) const {
  const ScopedStage stage(Stage::kPlanning);
  PlanResult r;
  const auto t0 = std::chrono::steady_clock::now();
  if (!world_.IsValid(start)) {
    r.status = PlanStatus::kStartInCollision;
    r.detail = "the segment starts in collision (" + world_.Explain(start) + ")";
    return r;
  }
  const Eigen::Isometry3d from = ik_.Forward(start);
  const double length = (X_BT.translation() - from.translation()).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(length / step_m)));
  std::string blocked;  // what the first colliding configuration touches
  const StraightLineIk line = SolveStraightLine(
      ik_, start, from, X_BT, n, kMaxJump, [this, &blocked](const Vector6d& a, const Vector6d& b) {
        if (SegmentValid(a, b)) return true;
        blocked = world_.Explain(world_.IsValid(b) ? Vector6d(0.5 * (a + b)) : b);
        return false;
      });
  r.path = line.path;
  if (line.failure != StraightLineIk::Failure::kNone) {
    const std::string where =
        " at " + std::to_string(line.failed_at_m) + " m of " + std::to_string(length);
    r.status = PlanStatus::kCartesianBlocked;
    r.detail = (line.failure == StraightLineIk::Failure::kNoIk   ? "no IK solution"
                : line.failure == StraightLineIk::Failure::kJump ? "a joint would jump"
                                                                  : "collision (" + blocked + ")") +
               where;
    return r;
  }
  r.status = PlanStatus::kPlanned;
  r.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace pomona
