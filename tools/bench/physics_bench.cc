// Physics speed of an orchard section: simulated seconds per wall-clock second (real-time
// factor) at the scenario's physics rate, single thread, every leaf and fruit present.
//
//   build/bin/pomona_bench_physics [SCENARIO] [--benchmark_* flags]
//
// "awake" keeps every fruit simulated every step (sleeping off: the worst case, what a robot
// disturbing the canopy costs); "sleeping" lets fruit at rest deactivate as Bullet does by default.

#include <benchmark/benchmark.h>

#include <string>

#include "common/scenario.h"
#include "sim/orchard_generator.h"
#include "sim/world.h"
#include "tools/bench/scenario_bench.h"

namespace {

std::string g_scenario = POMONA_SOURCE_DIR "/scenarios/paper_fankhauser.yaml";

void BM_Physics(benchmark::State& state, bool sleeping) {
  pomona::Scenario s = pomona::LoadScenario(g_scenario);
  s.physics.sleeping = sleeping;
  const pomona::Orchard orchard = pomona::GenerateOrchard(s.orchard, s.seed);
  pomona::World world(orchard, s.physics);
  const int steps_per_second = static_cast<int>(s.physics.rate_hz);
  world.Step(steps_per_second);  // settle for 1 s before timing
  for (auto _ : state) world.Step(steps_per_second);
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                             benchmark::Counter::kIsRate);
  state.counters["fruit"] = static_cast<double>(orchard.fruits.size());
  state.counters["leaves"] = static_cast<double>(orchard.leaves.size());
  state.counters["rate_hz"] = s.physics.rate_hz;
  state.SetLabel("1 iteration = 1 simulated second");
}

}  // namespace

BENCHMARK_CAPTURE(BM_Physics, awake, false)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK_CAPTURE(BM_Physics, sleeping, true)->Unit(benchmark::kMillisecond)->MinTime(3.0);

int main(int argc, char** argv) { return pomona::RunScenarioBenchmarks(argc, argv, g_scenario); }
