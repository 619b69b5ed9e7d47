#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "common/system_memory.h"

namespace pomona {
namespace {

constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;

double VmSizeBytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmSize:", 0) == 0) return 1024.0 * std::stod(line.substr(7));
  }
  return 0.0;
}

TEST(SystemMemoryTest, WorkersThatFitAreWhatTheMemoryHolds) {
  EXPECT_EQ(WorkersThatFit(1.0 * kGiB, 3.5 * kGiB, 8), 3);
  EXPECT_EQ(WorkersThatFit(1.0 * kGiB, 100.0 * kGiB, 4), 4);
  EXPECT_EQ(WorkersThatFit(1.0 * kGiB, 0.5 * kGiB, 4), 0);
  EXPECT_EQ(WorkersThatFit(0.0, 0.0, 2), 2);
}

TEST(SystemMemoryTest, AvailableMemoryIsWithinTheMachinesAndTheAddressSpaceLimit) {
  const double available = AvailableMemoryBytes();
  EXPECT_GT(available, 0.0);
  EXPECT_LT(available, static_cast<double>(sysconf(_SC_PHYS_PAGES)) * sysconf(_SC_PAGESIZE));
  // Under ulimit -v, what is left above the pages already mapped; in a child, as the limit binds.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const double vm = VmSizeBytes();
    const rlim_t limit = static_cast<rlim_t>(vm + 1.0 * kGiB);
    const rlimit as{limit, limit};
    if (setrlimit(RLIMIT_AS, &as) != 0) _exit(3);
    const double left = AvailableMemoryBytes();
    // 1 GiB above the mapped pages, less the little mapped since (tolerance 64 MiB).
    _exit(left <= 1.0 * kGiB && left > 1.0 * kGiB - 64.0 * 1024 * 1024 ? 0 : 4);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace pomona
