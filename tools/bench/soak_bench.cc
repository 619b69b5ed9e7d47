// pomona_bench_soak: many short episodes in one process (EpisodeRunner: one renderer, one EGL
// context), and the resident memory after a few of them and after all: a worker that leaks grows.
//   pomona_bench_soak [EPISODES=200] [FIRST=20]
// Each episode: the quickstart scenario cut to one tree, oracle perception, the global strategy.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "common/scenario.h"
#include "episode/episode.h"

namespace {

// VmRSS of this process, MiB.
double ResidentMiB() {
  std::ifstream status("/proc/self/status");
  std::string key;
  double kb = 0.0;
  while (status >> key) {
    if (key == "VmRSS:") {
      status >> kb;
      break;
    }
  }
  return kb / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 200;
  const int first = argc > 2 ? std::atoi(argv[2]) : 20;
  pomona::Scenario s = pomona::LoadScenario(
      POMONA_SOURCE_DIR "/scenarios/quickstart.yaml",
      {"orchard.trees=1", "perception.kind=oracle", "strategy.kind=global", "planner.max_iterations=5000"});
  pomona::EpisodeRunner runner(s);
  double at_first = 0.0;
  int fruit = 0;
  for (int e = 0; e < episodes; ++e) {
    fruit += static_cast<int>(runner.Run(e).fruits.size());
    if (e + 1 == first) at_first = ResidentMiB();
    if ((e + 1) % 10 == 0) std::fprintf(stderr, "soak: %d/%d episodes, %.1f MiB resident\n", e + 1, episodes, ResidentMiB());
  }
  const double at_end = ResidentMiB();
  std::printf("soak: %d episodes (%d fruit judged) in one process; resident %.1f MiB after %d, %.1f MiB after %d: "
              "%+.1f %%\n",
              episodes, fruit, at_first, first, at_end, episodes, 100.0 * (at_end - at_first) / at_first);
  return 0;
}
