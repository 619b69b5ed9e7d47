// Datasets as training, evaluation and the grasp sets read them (DatasetReader): the input is
// the files of a dataset folder, each begun by a line "--file RELATIVE/PATH--" (the text before
// the first such line is dataset.json). Every finished frame is labelled and loaded.

#include <string>

#include "fuzz/fuzz_common.h"
#include "perception/a3n/dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::filesystem::path dir = pomona::fuzz::FreshScratch();
  pomona::fuzz::WriteFolder(dir, std::string(reinterpret_cast<const char*>(data), size), "dataset.json");
  pomona::fuzz::ExpectClearError([&] {
    const pomona::a3n::DatasetReader reader(dir.string());
    for (const int i : reader.Frames()) {
      reader.Label(i);
      reader.LoadFrame(i);
    }
  });
  return 0;
}
