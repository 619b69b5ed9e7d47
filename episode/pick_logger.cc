#include "episode/pick_logger.h"

#include <algorithm>
#include <cstdio>
#include <limits>

namespace pomona {
namespace {

// What a failed attempt leaves its fruit with, should nothing else happen to it: a close view
// that found its place empty did not detect it; the others failed planning.
FruitOutcome FailureOutcome(PickStatus s) {
  return s == PickStatus::kLost ? FruitOutcome::kNotDetected
         : s == PickStatus::kNoIk ? FruitOutcome::kNoIk
                                  : FruitOutcome::kNoPath;
}

}  // namespace

PickLogger::PickLogger(Scene& scene, const HarvestLoop& loop, int episode,
                       std::function<void(const std::string&)> status, Recorder* recorder)
    : scene_(scene),
      loop_(loop),
      episode_(episode),
      status_(std::move(status)),
      recorder_(recorder),
      last_end_(scene.world.time()) {}

void PickLogger::Status(const std::string& line) const {
  if (status_) status_("episode " + std::to_string(episode_) + ": " + line);
}

int PickLogger::NearestAttached(const Eigen::Vector3d& c_W) const {
  const World& world = scene_.world;
  int best = -1;
  double best_d = kMatchDistance;
  for (int i = 0; i < world.fruit_count(); ++i) {
    const double d = (world.FruitPosition(i) - c_W).norm();
    if (world.IsAttached(i) && d < best_d) best = i, best_d = d;
  }
  return best;
}

RobotContacts PickLogger::Tally() {
  const RobotContacts c = scene_.robot.contacts();
  leaf_contacts_ += c.leaf_steps;
  branch_collisions_ += c.max_wood_impulse > kCollisionImpulse;
  scene_.robot.ResetContacts();
  return c;
}

HarvestLoop::Callbacks PickLogger::Callbacks() {
  HarvestLoop::Callbacks cb;
  cb.clock = [this] { return scene_.world.time(); };
  cb.frame = [this](const RgbdFrame& f) {
    if (f.camera != "base" || !recorder_) return;
    // The scan's, then each rescan's (episode_<e>_base_view_2.png, ...).
    ++base_frames_;
    recorder_->Still("base", "_base_view" + (base_frames_ > 1 ? "_" + std::to_string(base_frames_) : std::string()));
  };
  cb.pick_start = [this](const PickAttempt& a) { PickStart(a); };
  cb.rescan = [this] { Status("looking again for fruit no view found"); };
  cb.grasping = [this] {
    grasp_time_ = scene_.world.time();
    if (recorder_) recorder_->Grasping(pick_count_);
  };
  cb.closed = [this] {
    if (target_ >= 0) log_.fruit[target_].fingers_in_contact = scene_.robot.grasp_state().fingers_in_contact;
  };
  cb.pick_end = [this](const PickAttempt& a) { PickEnd(a); };
  return cb;
}

void PickLogger::PickStart(const PickAttempt& a) {
  Tally();  // the moves before this pick
  target_ = NearestAttached(a.estimate.centre_W);
  log_.intervals.push_back({scene_.world.time(), 1e18, target_});
  grasp_time_ = 1e18;
  ++pick_count_;
  Status("pick " + std::to_string(pick_count_) +
         (target_ >= 0 ? " (fruit " + std::to_string(scene_.orchard.fruits[target_].id) + ")" : " (no fruit there)"));
  if (recorder_) {
    recorder_->Path(a.path);
    recorder_->PickStart(pick_count_);
  }
}

std::string PickLogger::CollisionDetail(const RobotContacts& c, const PickAttempt& a) const {
  // Whether the planner knew of what was struck: the nearest occupied leaf of the map.
  double known = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& o : loop_.map().OccupiedCentres()) known = std::min(known, (o - c.worst_point).norm());
  const char* phase = c.worst_time_s < grasp_time_ ? "on the way in" : "after closing (pull, carry or release)";
  char what[320];
  std::snprintf(what, sizeof what,
                "%s struck %s %s (%.2f N s) at (%.2f, %.2f, %.2f) m, %.0f mm from the fruit centre, %.0f mm from "
                "the nearest map obstacle, in %s space",
                c.worst_part.c_str(), c.worst_struck.c_str(), phase, c.max_wood_impulse, c.worst_point.x(),
                c.worst_point.y(), c.worst_point.z(), 1000.0 * (c.worst_point - a.estimate.centre_W).norm(),
                1000.0 * known, loop_.map().Observed(c.worst_point) ? "observed" : "unseen");
  return what;
}

void PickLogger::PickEnd(const PickAttempt& a) {
  const World& world = scene_.world;
  const bool closed = Closed(a.status);
  const int aimed = closed ? target_ : NearestAttached(a.estimate.centre_W);
  attempts_.push_back({{"fruit", aimed >= 0 ? scene_.orchard.fruits[aimed].id : 0},
                       {"attempt", a.attempt},
                       {"status", ToString(a.status)},
                       {"detail", a.detail},
                       {"time_s", world.time()},
                       {"phase_s", a.phase_s},
                       {"plan_wall_time_s", a.plan_wall_time_s}});
  if (aimed >= 0) {
    FruitPicks& p = log_.fruit[aimed];
    ++p.attempts;
    for (const auto& [phase, t] : a.phase_s) {
      p.phase_s[phase] += t;
      p.pick_time_s += t;
    }
  }
  // A pick that gave up after a protective stop moved too: what it struck is its own.
  if (closed || (target_ >= 0 && a.phase_s.count("back_out"))) {
    log_.intervals.back().end_s = world.time();
    const RobotContacts c = Tally();
    if (target_ >= 0) {
      FruitPicks& p = log_.fruit[target_];
      const bool collided = c.max_wood_impulse > kCollisionImpulse;
      p.max_wood_impulse = std::max(p.max_wood_impulse, c.max_wood_impulse);
      p.executed = p.executed || closed || collided;
      if (!closed) p.planning_failure = FailureOutcome(a.status);
      if (collided && !p.collided) {
        p.collided = true;
        p.collision = CollisionDetail(c, a);
      }
      p.held = p.held || a.status == PickStatus::kPicked;
      p.cycle_time_s = world.time() - last_end_;
    }
    last_end_ = world.time();
    target_ = -1;
  } else if (aimed >= 0) {
    log_.fruit[aimed].planning_failure = FailureOutcome(a.status);
  }
}

}  // namespace pomona
