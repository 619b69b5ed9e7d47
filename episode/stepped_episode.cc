#include "episode/stepped_episode.h"

#include <memory>
#include <stdexcept>

#include "sim/renderer.h"

namespace pomona {

SteppedEpisode::SteppedEpisode(Scenario scenario)
    : scenario_(std::move(scenario)), worker_([this] { Work(); }) {}

SteppedEpisode::~SteppedEpisode() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = abandon_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void SteppedEpisode::WaitWhile(std::unique_lock<std::mutex>& lock, State s) {
  cv_.wait(lock, [&] { return state_ != s; });
}

void SteppedEpisode::Keep(const PickDecision& d) {
  decision_ = d;
  if (d.base) base_ = *d.base;
  if (d.wrist) wrist_ = *d.wrist;
  decision_.base = d.base ? &base_ : nullptr;
  decision_.wrist = d.wrist ? &wrist_ : nullptr;
  attempts_ = d.attempts ? *d.attempts : nlohmann::json::array();
  decision_.attempts = &attempts_;
}

void SteppedEpisode::Reset(std::uint64_t seed, int index) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (state_ == State::kDecision) {
    abandon_ = true;
    cv_.notify_all();
    cv_.wait(lock, [&] { return state_ == State::kIdle; });
  }
  scenario_.seed = seed;
  abandon_ = false;
  error_ = nullptr;
  start_ = index;
  state_ = State::kRunning;
  cv_.notify_all();
  WaitWhile(lock, State::kRunning);
  if (error_) std::rethrow_exception(error_);
}

void SteppedEpisode::Act(const PickOrder& order) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (state_ != State::kDecision) throw std::logic_error("no pick decision is pending: reset first");
  bool open = false;
  for (const PickDecision::Target& t : decision_.open) open = open || t.track == order.track;
  if (!open) throw std::invalid_argument("track " + std::to_string(order.track) + " is not an open target");
  order_ = order;
  state_ = State::kRunning;
  cv_.notify_all();
  WaitWhile(lock, State::kRunning);
  if (error_) std::rethrow_exception(error_);
}

void SteppedEpisode::Work() {
  std::unique_ptr<Renderer> renderer;  // made, and used, on this thread only
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [&] { return quit_ || start_.has_value(); });
    if (quit_) return;
    const int index = *start_;
    start_.reset();
    const Scenario s = scenario_;
    EpisodeOptions options;
    options.choose = [&](const PickDecision& d) {
      // Called on this thread with the lock released: take it, publish, wait for the order.
      std::unique_lock<std::mutex> inner(mutex_);
      Keep(d);
      state_ = State::kDecision;
      cv_.notify_all();
      cv_.wait(inner, [&] { return abandon_ || order_.has_value(); });
      if (abandon_) throw Abandon{};
      const PickOrder order = *order_;
      order_.reset();
      return order;
    };
    options.ended = [&](const PickDecision& d) {
      std::lock_guard<std::mutex> inner(mutex_);
      Keep(d);
    };
    lock.unlock();
    EpisodeResult result;
    std::exception_ptr error;
    bool abandoned = false;
    try {
      result = RunEpisode(s, index, renderer, options);
    } catch (const Abandon&) {
      abandoned = true;
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (abandoned) {
      state_ = State::kIdle;
    } else {
      result_ = std::move(result);
      error_ = error;
      state_ = State::kDone;
    }
    cv_.notify_all();
  }
}

}  // namespace pomona
