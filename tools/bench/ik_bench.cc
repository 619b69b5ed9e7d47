// UR5 closed-form inverse kinematics: calls per second on one core (all solutions per call,
// joint limits applied, sorted from the seed), over random reachable poses.
//
//   build/bin/pomona_bench_ik [--benchmark_* flags]

#include <benchmark/benchmark.h>

#include "common/rng.h"
#include "planning/ur5_ik.h"

namespace {

void BM_Ur5Ik(benchmark::State& state) {
  const pomona::Ur5Ik ik;
  pomona::Rng rng(1, "ik_bench");
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 1024; ++i) {
    pomona::Vector6d q;
    for (int k = 0; k < 6; ++k) q[k] = rng.Uniform(-M_PI, M_PI);
    poses.push_back(ik.Forward(q));
  }
  const pomona::Vector6d seed = pomona::Vector6d::Zero();
  size_t i = 0, solutions = 0;
  for (auto _ : state) {
    const auto sols = ik.Solve(poses[i++ & 1023], seed);
    solutions += sols.size();
    benchmark::DoNotOptimize(sols.data());
  }
  state.counters["calls_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["solutions_per_call"] =
      static_cast<double>(solutions) / static_cast<double>(state.iterations());
}

}  // namespace

BENCHMARK(BM_Ur5Ik)->MinTime(2.0);
BENCHMARK_MAIN();
