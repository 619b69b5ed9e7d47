// Rendering and dataset throughput for an orchard section at the base camera's resolution.
//
//   build/bin/pomona_bench_render [SCENARIO] [--benchmark_* flags]
//
// render: colour + depth + instance ids in one pass, read back (the shadow map is cached while
// the scene and the sun do not change). noise: the D435 model on one frame. labels: the labels
// and ground-truth grasps of one frame. Camera poses cycle over views 0.3 - 1.2 m from the canopy.

#include <benchmark/benchmark.h>

#include <string>

#include "common/scenario.h"
#include "sim/camera_rig.h"
#include "sim/d435_noise.h"
#include "sim/labels.h"
#include "sim/orchard_generator.h"
#include "sim/renderer.h"
#include "tools/bench/scenario_bench.h"

namespace {

std::string g_scenario = POMONA_SOURCE_DIR "/scenarios/paper_fankhauser.yaml";

struct Fixture {
  pomona::Scenario s;
  pomona::Orchard orchard;
  pomona::Renderer renderer;
  pomona::CameraIntrinsics k;
  std::vector<Eigen::Isometry3d> poses;
  Fixture() {
    s = pomona::LoadScenario(g_scenario);
    orchard = pomona::GenerateOrchard(s.orchard, s.seed);
    renderer.SetScene(orchard);
    renderer.SetLighting(pomona::MakeLighting(s.render));
    k = pomona::IntrinsicsOf(s.cameras.base);
    poses.push_back(pomona::BaseCameraPose(s));
    for (double d : {0.3, 0.6, 0.9, 1.2}) {
      const Eigen::Vector3d target(0.0, -0.3, 1.5);
      poses.push_back(pomona::LookAt(target + Eigen::Vector3d(0.1, -d, 0.05), target));
    }
  }
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_Render(benchmark::State& state) {
  Fixture& f = Get();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.renderer.Render(f.k, f.poses[i++ % f.poses.size()], "base"));
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                             benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(f.renderer.triangle_count());
  state.SetLabel(f.renderer.gl_renderer());
}

void BM_Noise(benchmark::State& state) {
  Fixture& f = Get();
  const pomona::RgbdFrame frame = f.renderer.Render(f.k, f.poses[0], "base");
  pomona::Rng rng(1, "sensor_noise");
  for (auto _ : state) benchmark::DoNotOptimize(pomona::ApplyD435Noise(frame, f.s.sensor, rng));
}

void BM_Labels(benchmark::State& state) {
  Fixture& f = Get();
  const pomona::RgbdFrame frame = f.renderer.Render(f.k, f.poses[0], "base");
  size_t n = 0;
  for (auto _ : state) {
    const auto labels = pomona::LabelFrame(frame, f.orchard);
    n = labels.size();
  }
  state.counters["fruit_in_view"] = static_cast<double>(n);
}

}  // namespace

BENCHMARK(BM_Render)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_Noise)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Labels)->Unit(benchmark::kMillisecond)->MinTime(2.0);

int main(int argc, char** argv) { return pomona::RunScenarioBenchmarks(argc, argv, g_scenario); }
