#pragma once

// What became of a fruit in an episode, and what one pick attempt ended in. Strings appear only
// in reports (ToString) and when reading them back (ParseEnum).

#include "common/enum_names.h"

namespace pomona {

// One per fruit in the arm's workspace at the end of an episode (episode/judge.h says when each
// applies).
enum class FruitOutcome {
  kHarvested,
  kNotDetected,
  kNoIk,
  kNoPath,
  kCollision,
  kSlip,
  kDetachFailed,
  kDropped,
  kTimeout,
};

template <>
struct EnumNames<FruitOutcome> {
  static constexpr std::pair<FruitOutcome, const char*> kNames[] = {
      {FruitOutcome::kHarvested, "harvested"},   {FruitOutcome::kNotDetected, "not_detected"},
      {FruitOutcome::kNoIk, "no_ik"},            {FruitOutcome::kNoPath, "no_path"},
      {FruitOutcome::kCollision, "collision"},   {FruitOutcome::kSlip, "slip"},
      {FruitOutcome::kDetachFailed, "detach_failed"}, {FruitOutcome::kDropped, "dropped"},
      {FruitOutcome::kTimeout, "timeout"}};
};

// How one pick attempt of the harvest loop ended (harvest/harvest_loop.h).
enum class PickStatus {
  kPicked,   // still held over the bin after the pull, and released there
  kNotHeld,  // closed, pulled and went to the bin without the fruit
  kNoIk,     // the pre-grasp pose has no collision-free IK solution
  kNoPath,   // no path to it, or the straight approach is blocked
  kLost,     // the close view did not see it again and showed its place empty; nothing tried
};

template <>
struct EnumNames<PickStatus> {
  static constexpr std::pair<PickStatus, const char*> kNames[] = {{PickStatus::kPicked, "picked"},
                                                                   {PickStatus::kNotHeld, "not_held"},
                                                                   {PickStatus::kNoIk, "no_ik"},
                                                                   {PickStatus::kNoPath, "no_path"},
                                                                   {PickStatus::kLost, "lost"}};
};

// How an episode of a batch ended: judged, or stopped before it could be (its fruit are not
// counted; episode/batch.h).
enum class EpisodeStatus {
  kOk,        // ran to its end and every fruit was judged
  kCrashed,   // its worker process died (a signal, or exited without a result)
  kTimedOut,  // still running past the batch's episode timeout; its worker was killed
  kSimError,  // the physics blew up (a non-finite state)
};

template <>
struct EnumNames<EpisodeStatus> {
  static constexpr std::pair<EpisodeStatus, const char*> kNames[] = {
      {EpisodeStatus::kOk, "ok"},
      {EpisodeStatus::kCrashed, "crashed"},
      {EpisodeStatus::kTimedOut, "timed_out"},
      {EpisodeStatus::kSimError, "sim_error"}};
};

// The gripper closed on the fruit (picked or not held): the pick moved the fruit itself.
inline bool Closed(PickStatus s) { return s == PickStatus::kPicked || s == PickStatus::kNotHeld; }
inline bool PlanningFailed(PickStatus s) { return s == PickStatus::kNoIk || s == PickStatus::kNoPath; }

}  // namespace pomona
