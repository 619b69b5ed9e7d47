#pragma once

// The episode profile: wall time by stage. A ScopedStage adds the wall time it spans to its
// stage's tally on the calling thread; an episode runs on one thread and reports what its tally
// gained while it ran. Stages may nest (collision checks inside planning) and then count in both.

#include <array>
#include <chrono>
#include <cstddef>

#include "common/enum_names.h"

namespace pomona {

enum class Stage { kPhysics, kRendering, kNoise, kPerception, kMap, kPlanning, kCollision, kCount };
template <>
struct EnumNames<Stage> {
  static constexpr std::pair<Stage, const char*> kNames[] = {
      {Stage::kPhysics, "physics"},       {Stage::kRendering, "rendering"}, {Stage::kNoise, "noise"},
      {Stage::kPerception, "perception"}, {Stage::kMap, "map"},             {Stage::kPlanning, "planning"},
      {Stage::kCollision, "collision_checks"}};
};

constexpr std::size_t kStages = static_cast<std::size_t>(Stage::kCount);
using StageTimes = std::array<double, kStages>;  // seconds, by Stage

// This thread's tally since it started.
StageTimes& ThreadStageTimes();

class ScopedStage {
 public:
  explicit ScopedStage(Stage s) : stage_(s), t0_(std::chrono::steady_clock::now()) {}
  ~ScopedStage() {
    ThreadStageTimes()[static_cast<std::size_t>(stage_)] +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  ScopedStage(const ScopedStage&) = delete;
  ScopedStage& operator=(const ScopedStage&) = delete;

 private:
  Stage stage_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace pomona
