#include "perception/fruit_tracker.h"

namespace pomona {

const TrackedFruit* FruitTracker::Match(const Eigen::Vector3d& centre) const {
  const TrackedFruit* best = nullptr;
  double best_d = match_;
  for (const TrackedFruit& t : tracks_) {
    const double d = (t.best.centre_W - centre).norm();
    if (d <= best_d) {
      best_d = d;
      best = &t;
    }
  }
  return best;
}

const TrackedFruit* FruitTracker::Find(int id) const {
  for (const TrackedFruit& t : tracks_) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

int FruitTracker::Update(const GraspEstimate& e) {
  if (!e.ok) return 0;
  if (const TrackedFruit* m = Match(e.centre_W)) {
    TrackedFruit& t = tracks_[m - tracks_.data()];
    ++t.observations;
    if (t.closed) return t.id;
    if (e.view_distance_m <= t.best.view_distance_m) t.best = e;
    return t.id;
  }
  tracks_.push_back({next_id_++, e, 1});
  return tracks_.back().id;
}

void FruitTracker::Close(int id) {
  for (TrackedFruit& t : tracks_) {
    if (t.id == id) t.closed = true;
  }
}

std::vector<const TrackedFruit*> FruitTracker::open() const {
  std::vector<const TrackedFruit*> out;
  for (const TrackedFruit& t : tracks_) {
    if (!t.closed) out.push_back(&t);
  }
  return out;
}

}  // namespace pomona
