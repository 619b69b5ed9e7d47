#pragma once

// Fuses the estimates of the same fruit across frames (the global view, then local views):
// an estimate within `match_distance_m` of a track's centre is that fruit; each track keeps the
// estimate from its nearest view (the D435's error grows with distance squared). A closed track
// (picked, or given up) stays, so that later views of the same place do not bring it back.

#include <vector>

#include "perception/types.h"

namespace pomona {

struct TrackedFruit {
  int id = 0;               // 1, 2, ... in order of first sight
  GraspEstimate best;
  int observations = 0;
  bool closed = false;
};

class FruitTracker {
 public:
  explicit FruitTracker(double match_distance_m = 0.05) : match_(match_distance_m) {}
  // Adds an estimate (ignored unless ok); returns the id of its track.
  int Update(const GraspEstimate& estimate);
  // The track whose centre is nearest `centre` within the match distance, or nullptr.
  const TrackedFruit* Match(const Eigen::Vector3d& centre) const;
  const TrackedFruit* Find(int id) const;
  // Takes a fruit off the list of targets (picked, or given up).
  void Close(int id);
  // Every track, closed ones included, in order of first sight.
  const std::vector<TrackedFruit>& tracks() const { return tracks_; }
  // The open ones.
  std::vector<const TrackedFruit*> open() const;

 private:
  double match_;
  int next_id_ = 1;
  std::vector<TrackedFruit> tracks_;
};

}  // namespace pomona
