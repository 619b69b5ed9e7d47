#pragma once

// main() of the benchmarks that run on a scenario: Google Benchmark's flags, then an optional
// scenario file that replaces `scenario` (the benchmark's default).

#include <benchmark/benchmark.h>

#include <string>

namespace pomona {

inline int RunScenarioBenchmarks(int argc, char** argv, std::string& scenario) {
  benchmark::Initialize(&argc, argv);
  if (argc > 1) scenario = argv[1];
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace pomona
