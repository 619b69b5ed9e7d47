#include "common/system_memory.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

namespace pomona {
namespace {

constexpr double kUnlimited = std::numeric_limits<double>::infinity();

// A "Key: N kB" line of a /proc file, in bytes; infinity when absent.
double ProcKilobytes(const char* path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return 1024.0 * std::stod(line.substr(key.size() + 1));
  }
  return kUnlimited;
}

// One number in a cgroup file; infinity for "max" or when unreadable.
double CgroupValue(const std::string& file) {
  std::ifstream in(file);
  std::string text;
  if (!(in >> text) || text == "max") return kUnlimited;
  return std::stod(text);
}

// Headroom under the cgroup v2 memory.max of this process, or of any cgroup above it.
double CgroupHeadroom() {
  std::ifstream in("/proc/self/cgroup");
  std::string line, path;
  while (std::getline(in, line)) {
    if (line.rfind("0::", 0) == 0) path = line.substr(3);
  }
  if (path.empty()) return kUnlimited;
  double headroom = kUnlimited;
  for (std::string p = path;; p = p.substr(0, p.rfind('/'))) {
    const std::string dir = "/sys/fs/cgroup" + p;
    const double max = CgroupValue(dir + "/memory.max");
    if (max != kUnlimited) headroom = std::min(headroom, max - CgroupValue(dir + "/memory.current"));
    if (p.empty() || p == "/") break;
  }
  return headroom;
}

}  // namespace

double AvailableMemoryBytes() {
  double available = std::min(ProcKilobytes("/proc/meminfo", "MemAvailable"), CgroupHeadroom());
  rlimit as{};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
    const double mapped = ProcKilobytes("/proc/self/status", "VmSize");
    available = std::min(available, static_cast<double>(as.rlim_cur) - (std::isfinite(mapped) ? mapped : 0.0));
  }
  return std::max(0.0, available);
}

int WorkersThatFit(double per_worker, double available, int jobs) {
  if (per_worker <= 0.0) return jobs;
  return static_cast<int>(std::min<double>(jobs, std::floor(available / per_worker)));
}

}  // namespace pomona
