// Collision checks per second for the UR5 against an octree of the scenario's wood (points
// sampled on its branches, at the map's resolution), the robot's base and the ground, set up as
// an episode's planner has them; one core.
//
//   build/bin/pomona_bench_collision [SCENARIO] [--benchmark_* flags]

#include <benchmark/benchmark.h>

#include "common/rng.h"
#include "planning/collision_world.h"
#include "planning/urdf_loader.h"
#include "sim/orchard_generator.h"
#include "tools/bench/scenario_bench.h"
#include "episode/scene.h"
#include "episode/scene_points.h"

namespace {

std::string g_scenario = POMONA_SOURCE_DIR "/scenarios/quickstart.yaml";

void BM_IsValid(benchmark::State& state) {
  const pomona::Scenario s = pomona::LoadScenario(g_scenario);
  const pomona::Orchard orchard = pomona::GenerateOrchard(s.orchard, s.seed);
  const pomona::RobotModel model = pomona::LoadUrdfFile(pomona::Ur5UrdfPath());
  const Eigen::Isometry3d X_WB = pomona::ArmBasePose(s);
  pomona::CollisionWorld world(model, s.planner.padding_m, "tool0", s.gripper.open_angle_rad);
  world.AddRobotSurroundings(pomona::RobotBaseShapes(X_WB.translation().z(), pomona::MastMount(s)),
                             X_WB.translation().z());
  world.SetObstaclePoints(pomona::ObstaclePointsInBase(orchard, X_WB, 0.5 * s.map.resolution), s.map.resolution);
  pomona::Rng rng(3, "collision_bench");
  std::vector<pomona::Vector6d> qs;
  for (int i = 0; i < 4096; ++i) {
    pomona::Vector6d q;
    for (int k = 0; k < 6; ++k) q[k] = rng.Uniform(-M_PI, M_PI);
    qs.push_back(q);
  }
  size_t i = 0, valid = 0;
  for (auto _ : state) valid += world.IsValid(qs[i++ & 4095]);
  state.counters["checks_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["valid_fraction"] = static_cast<double>(valid) / state.iterations();
  state.counters["voxels"] = static_cast<double>(world.occupied_voxels());
}

}  // namespace

BENCHMARK(BM_IsValid)->MinTime(2.0);

int main(int argc, char** argv) { return pomona::RunScenarioBenchmarks(argc, argv, g_scenario); }
