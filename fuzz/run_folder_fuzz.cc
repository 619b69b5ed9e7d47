// Run folders as `pomona run --resume`, `merge`, `compare` and `report` read them: the input is
// the files of a run folder, each begun by a line "--file NAME--" (the text before the first is
// run.json). What is read is then reported on, as merge and report do.

#include <string>

#include "episode/batch.h"
#include "episode/report.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::filesystem::path dir = pomona::fuzz::FreshScratch();
  pomona::fuzz::WriteFolder(dir, std::string(reinterpret_cast<const char*>(data), size), "run.json");
  pomona::fuzz::ExpectClearError([&] {
    const pomona::RunFolder folder = pomona::RunFolder::Read(dir.string());
    const pomona::Scenario s = pomona::ParseScenario(folder.manifest.scenario, "run.json");
    pomona::HarvestReport(s, folder.Results(), 0.0);
  });
  return 0;
}
