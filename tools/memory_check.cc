#include "tools/memory_check.h"

#include <cstdio>
#include <stdexcept>

#include "common/system_memory.h"
#include "sim/memory_estimate.h"

namespace pomona {

int CheckMemory(const Scenario& s, const std::string& source, int jobs) {
  const MemoryEstimate e = EstimateEpisodeMemory(s);
  const double available = AvailableMemoryBytes();
  const int fit = WorkersThatFit(e.total_bytes(), available, jobs);
  if (fit < 1) {
    throw std::runtime_error(source + ": an episode of this scenario needs " + e.Describe() + ", more than the " +
                             GiB(available) + " this machine has available; lower orchard.trees, "
                             "orchard.fruit.per_tree, orchard.leaves.per_metre or the cameras' size");
  }
  if (fit < jobs) {
    std::fprintf(stderr, "memory: %d workers at %s each need more than the %s available: running %d at a time\n",
                 jobs, GiB(e.total_bytes()).c_str(), GiB(available).c_str(), fit);
  }
  return fit;
}

}  // namespace pomona
