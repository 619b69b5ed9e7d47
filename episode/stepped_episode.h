#pragma once

// A harvest episode stepped one pick decision at a time by a caller that holds the thread of
// control (a learning agent; the Python HarvestEnv): each decision is where the harvest loop
// would choose its next target (EpisodeOptions::choose), and the caller's PickOrder is taken
// there. The episode runs on a worker thread of this object's own, which keeps the renderer (one
// EGL context) for every episode; the caller's thread waits while the episode runs. Episodes are
// those of RunEpisode: the same seed, index and choices give the same episode, and the harvest
// loop's own choices give exactly RunEpisode's.

#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "common/rgbd_frame.h"
#include "common/scenario.h"
#include "episode/episode.h"

namespace pomona {

class SteppedEpisode {
 public:
  explicit SteppedEpisode(Scenario scenario);
  ~SteppedEpisode();  // abandons an episode under way
  SteppedEpisode(const SteppedEpisode&) = delete;
  SteppedEpisode& operator=(const SteppedEpisode&) = delete;

  // Starts episode `index` of the scenario with its seed replaced by `seed`, abandoning any
  // episode under way, and returns at its first decision or, when the scans found nothing to
  // pick, at its end. Rethrows what the episode threw.
  void Reset(std::uint64_t seed, int index);
  // Takes the order at the current decision and returns at the next one or at the end. Throws
  // std::logic_error when no decision is pending (none started, or ended) and
  // std::invalid_argument for a track that is not open (the decision stays pending).
  void Act(const PickOrder& order);

  bool done() const { return state_ == State::kDone; }
  // The pending decision, or once done the final tallies (no targets); frames and attempts point
  // into this object and stay valid until the next Reset or Act.
  const PickDecision& decision() const { return decision_; }
  // Once done: the judged episode.
  const EpisodeResult& result() const { return result_; }
  const Scenario& scenario() const { return scenario_; }

 private:
  enum class State { kIdle, kRunning, kDecision, kDone };
  struct Abandon {};  // thrown into the episode to end it early
  void Work();
  // Keeps d with copies of what it points to (the episode's frames die with it).
  void Keep(const PickDecision& d);
  void WaitWhile(std::unique_lock<std::mutex>& lock, State s);

  Scenario scenario_;
  std::mutex mutex_;
  std::condition_variable cv_;
  State state_ = State::kIdle;
  std::optional<int> start_;        // an episode index for the worker to start
  std::optional<PickOrder> order_;  // the caller's order at a decision
  bool abandon_ = false, quit_ = false;
  std::exception_ptr error_;
  PickDecision decision_;
  RgbdFrame base_, wrist_;
  nlohmann::json attempts_;
  EpisodeResult result_;
  std::thread worker_;  // last: it starts once the rest is built
};

}  // namespace pomona
