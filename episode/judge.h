#pragma once

// The judge: what became of each fruit, from the log of the picks and the state the episode
// ended in. A plain function of its inputs (no physics), so every rule is unit-tested alone.
//
// Outcomes, the first that applies:
//   collision      a pick aimed at it struck wood, a post or a wire above kCollisionImpulse;
//   harvested      a pick aimed at it was executed and it lies in the bin at the end;
//   dropped        a pick held it over the bin but it is not in the bin at the end;
//   slip           a pick closed on it and it came off the stem, but not with the gripper;
//   detach_failed / slip  a pick closed on it and it is still on the tree: detach_failed when
//                  its stem carried what detaches the scenario's weakest stems (the gripper
//                  delivered enough), slip when not (the grip slid);
//   dropped        no pick closed on it but it came off (knocked off by another pick, or by the
//                  arm moving between picks);
//   not_detected   no estimate within kMatchDistance of its centre;
//   timeout        detected but never tried before strategy.episode_time_limit_s;
//   no_ik / no_path  detected, and its last try failed planning (or its estimate lies beyond
//                  the arm's reach: no_ik).

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/outcome.h"
#include "common/scenario.h"
#include "sim/world.h"

namespace pomona {

constexpr double kCollisionImpulse = 0.5;  // N s in one physics step: a strike, not a brush
constexpr double kMatchDistance = 0.05;    // m: an estimate this close to a fruit's centre is it

// What the picks aimed at one fruit did.
struct FruitPicks {
  bool executed = false;   // a pick closed on it, or struck wood on its way in
  bool collided = false;   // a pick aimed at it struck wood above kCollisionImpulse
  std::string collision;   // what struck what, where, when collided
  bool held = false;       // a pick reported it held over the bin
  // Its last try's planning failure (no_ik, no_path; not_detected when a close view found its
  // place empty), when no pick was executed.
  std::optional<FruitOutcome> planning_failure;
  double cycle_time_s = 0.0;        // simulated, from the end of the pick before to its own
  double max_wood_impulse = 0.0;    // N s, the hardest step of contact during its picks
  int fingers_in_contact = 0;       // once the gripper had closed on it
  int attempts = 0;                 // tries aimed at it
  double pick_time_s = 0.0;         // simulated seconds of its picks
  std::map<std::string, double> phase_s;  // those seconds by phase (PickAttempt::phase_s)
};

// A pick in simulated time, and the fruit (index) it aimed at, -1 if none.
struct PickInterval {
  double start_s = 0.0;
  double end_s = 1e18;
  int fruit = -1;
};

struct PickLog {
  std::map<int, FruitPicks> fruit;     // by fruit index
  std::vector<PickInterval> intervals;  // in order
};

// One fruit as the episode left it.
struct FruitEnd {
  bool in_bin = false;
  bool attached = true;
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();
  StemLoad stem_peak;  // the largest load its stem carried
};

struct Judgement {
  FruitOutcome outcome = FruitOutcome::kNotDetected;
  std::string detail;         // more on a collision, a dropped or a slipped fruit
  double cycle_time_s = 0.0;  // harvested: its cycle
};

// The outcome of fruit `index`. `detected`: an estimate matched it; `timed_out`: the loop ran
// out of time before trying it; `detachments` are the world's (any fruit); `fruit_ids` the
// orchard's ids by index (for messages); `stem` the scenario's stem ranges.
Judgement JudgeFruit(int index, const FruitEnd& end, bool detected, bool timed_out, const PickLog& log,
                     const std::vector<Detachment>& detachments, const std::vector<int>& fruit_ids,
                     const StemConfig& stem);

// A fruit a pick closed on and left on the tree: detach_failed if the stem's peak load would have
// detached the scenario's weakest stems (the lower ends of its threshold ranges combined as in
// the stem's failure criterion), else slip.
FruitOutcome StillAttachedOutcome(const StemLoad& peak, const StemConfig& stem);

}  // namespace pomona
