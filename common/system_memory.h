#pragma once

namespace pomona {

// The memory a new process may still take: the least of the kernel's MemAvailable, the headroom
// under this process's cgroup memory.max, and that under its address-space limit (ulimit -v).
double AvailableMemoryBytes();

// How many of `jobs` workers needing `per_worker` bytes each fit in `available` (0: not one).
int WorkersThatFit(double per_worker, double available, int jobs);

}  // namespace pomona
