#include "episode/judge.h"

#include <algorithm>
#include <cstdio>

namespace pomona {

FruitOutcome StillAttachedOutcome(const StemLoad& peak, const StemConfig& st) {
  const double pull = std::max(0.0, peak.tension_n) / st.pull_threshold_n.lo;
  const double twist = peak.twist_nm / st.twist_threshold_nm.lo;
  const double bend = peak.bend_nm / st.bend_threshold_nm.lo;
  return pull * pull + twist * twist + bend * bend >= 1.0 ? FruitOutcome::kDetachFailed : FruitOutcome::kSlip;
}

namespace {

// Where a fruit that fell without being grasped came off, and under which load.
std::string KnockedOffDetail(int index, const PickLog& log, const std::vector<Detachment>& detachments,
                             const std::vector<int>& fruit_ids) {
  std::string detail = "fell while the arm moved between picks";
  for (const Detachment& d : detachments) {
    if (d.fruit != index) continue;
    // Before the first pick the arm was taking the strategy's views.
    if (log.intervals.empty() || d.time_s < log.intervals.front().start_s) {
      detail = "fell while the arm took its views, before the first pick";
    }
    for (const PickInterval& t : log.intervals) {
      if (d.time_s >= t.start_s && d.time_s <= t.end_s) {
        detail = t.fruit >= 0 ? "knocked off during the pick of fruit " + std::to_string(fruit_ids.at(t.fruit))
                              : "knocked off during a pick";
      }
    }
    char load[96];
    std::snprintf(load, sizeof load, " (%s: %.1f N pull, %.3f N m twist, %.3f N m bend)", d.cause.c_str(),
                  d.load.tension_n, d.load.twist_nm, d.load.bend_nm);
    detail += load;
  }
  return detail;
}

}  // namespace

Judgement JudgeFruit(int index, const FruitEnd& end, bool detected, bool timed_out, const PickLog& log,
                     const std::vector<Detachment>& detachments, const std::vector<int>& fruit_ids,
                     const StemConfig& stem) {
  Judgement j;
  const auto p = log.fruit.find(index);
  const bool executed = p != log.fruit.end() && p->second.executed;
  const bool detached = !end.attached;
  if (executed && p->second.collided) {
    j.outcome = FruitOutcome::kCollision;
    j.detail = p->second.collision;
  } else if (executed && end.in_bin) {
    j.outcome = FruitOutcome::kHarvested;
    j.cycle_time_s = p->second.cycle_time_s;
  } else if (executed && detached) {
    j.outcome = p->second.held ? FruitOutcome::kDropped : FruitOutcome::kSlip;
    char where[96];
    std::snprintf(where, sizeof where, " (it lies at (%.2f, %.2f, %.2f) m)", end.position_W.x(), end.position_W.y(),
                  end.position_W.z());
    j.detail = std::string(p->second.held ? "held over the bin, not in it at the end"
                                          : "came off the stem but not with the gripper") + where;
  } else if (executed) {
    j.outcome = StillAttachedOutcome(end.stem_peak, stem);
  } else if (detached) {
    j.outcome = FruitOutcome::kDropped;
    j.detail = KnockedOffDetail(index, log, detachments, fruit_ids);
  } else if (!detected) {
    j.outcome = FruitOutcome::kNotDetected;
  } else if (timed_out) {
    j.outcome = FruitOutcome::kTimeout;
  } else if (p != log.fruit.end() && p->second.planning_failure) {
    j.outcome = *p->second.planning_failure;
  } else {
    j.outcome = FruitOutcome::kNoIk;  // detected, but its estimate lies beyond the arm's reach
  }
  return j;
}

}  // namespace pomona
