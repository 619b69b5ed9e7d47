// Scenario YAML and --set values: ParseScenario as `pomona validate/run/...` read a scenario file.
// Lines "#--set key=value" (YAML comments) are passed as --set overrides too. A scenario that
// loads must dump to YAML that loads back as itself.

#include <sstream>
#include <string>
#include <vector>

#include "common/scenario.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> overrides;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("#--set ", 0) == 0) overrides.push_back(line.substr(7));
  }
  std::string dump;
  pomona::fuzz::ExpectClearError([&] { dump = pomona::DumpScenario(pomona::ParseScenario(text, "fuzz.yaml", overrides)); });
  if (dump.empty()) return 0;
  std::string again;
  try {
    again = pomona::DumpScenario(pomona::ParseScenario(dump, "dump.yaml"));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: the dump of a valid scenario does not load: %s\n%s", e.what(), dump.c_str());
    std::abort();
  }
  if (again != dump) {
    std::fprintf(stderr, "fuzz: the dump does not load back as itself\n--- first\n%s--- again\n%s", dump.c_str(),
                 again.c_str());
    std::abort();
  }
  return 0;
}
