// Trajectory timing (TimeOptimalTrajectory) on random UR5 paths of a few waypoints, as the
// harvest loop times each planned motion (UR5 limits, 240 Hz samples).

#include <benchmark/benchmark.h>

#include "common/rng.h"
#include "planning/trajectory_timing.h"

namespace {

void BM_TimeOptimalTrajectory(benchmark::State& state) {
  pomona::Rng rng(17);
  std::vector<std::vector<Eigen::VectorXd>> paths;
  for (int i = 0; i < 16; ++i) {
    std::vector<Eigen::VectorXd> p;
    Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
    for (int w = 0; w < state.range(0); ++w) {
      for (int k = 0; k < 6; ++k) q[k] += rng.Uniform(-0.8, 0.8);
      p.push_back(q);
    }
    paths.push_back(p);
  }
  const Eigen::VectorXd limit = Eigen::VectorXd::Constant(6, M_PI);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(pomona::TimeOptimalTrajectory(paths[i++ % paths.size()], limit, limit));
  }
}
BENCHMARK(BM_TimeOptimalTrajectory)->ArgName("waypoints")->Arg(2)->Arg(6)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
