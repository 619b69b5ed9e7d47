// Physics speed of an orchard section: simulated seconds per wall-clock second (real-time
// factor) at the scenario's physics rate, single thread, every leaf and fruit present.
//
//   build/bin/pomona_bench_physics [SCENARIO] [--benchmark_* flags]
//
// "awake" keeps every fruit simulated every step (sleeping off: what a robot disturbing the
// canopy costs); "swinging" is awake with every fruit pushed sideways at the start of each
// simulated second (for 50 ms, a third of the force whose moment would bend its stem off), so
// that the canopy swings and fruit knock into each other and the wood; "sleeping" lets fruit at
// rest deactivate as Bullet does by default.

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "common/scenario.h"
#include "sim/orchard_generator.h"
#include "sim/world.h"
#include "tools/bench/scenario_bench.h"

namespace {

std::string g_scenario = POMONA_SOURCE_DIR "/scenarios/paper_fankhauser.yaml";

void BM_Physics(benchmark::State& state, bool sleeping, bool swinging) {
  pomona::Scenario s = pomona::LoadScenario(g_scenario);
  s.physics.sleeping = sleeping;
  const pomona::Orchard orchard = pomona::GenerateOrchard(s.orchard, s.seed);
  pomona::World world(orchard, s.physics);
  const int steps_per_second = static_cast<int>(s.physics.rate_hz);
  const int push_steps = steps_per_second / 20;
  world.Step(steps_per_second);  // settle for 1 s before timing
  for (auto _ : state) {
    if (!swinging) {
      world.Step(steps_per_second);
      continue;
    }
    for (int i = 0; i < world.fruit_count(); ++i) {
      const pomona::Fruit& f = orchard.fruits[static_cast<size_t>(i)];
      const double heading = 2.399963 * i;  // the golden angle: directions spread evenly
      const double force = f.bend_threshold_nm / (f.stem_length + f.radius) / 3.0;
      world.SetFruitWrench(i, force * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0), Eigen::Vector3d::Zero());
    }
    world.Step(push_steps);
    for (int i = 0; i < world.fruit_count(); ++i) world.SetFruitWrench(i, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    world.Step(steps_per_second - push_steps);
  }
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                             benchmark::Counter::kIsRate);
  state.counters["fruit"] = static_cast<double>(orchard.fruits.size());
  state.counters["leaves"] = static_cast<double>(orchard.leaves.size());
  state.counters["rate_hz"] = s.physics.rate_hz;
  state.SetLabel("1 iteration = 1 simulated second");
}

}  // namespace

BENCHMARK_CAPTURE(BM_Physics, awake, false, false)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK_CAPTURE(BM_Physics, swinging, false, true)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK_CAPTURE(BM_Physics, sleeping, true, false)->Unit(benchmark::kMillisecond)->MinTime(3.0);

int main(int argc, char** argv) { return pomona::RunScenarioBenchmarks(argc, argv, g_scenario); }
