// COCO RLE counts strings (RleFromString, RleDecode) with the image size a COCO file gives
// beside them. A mask that decodes must encode to a string that decodes to the same mask.

#include <fuzzer/FuzzedDataProvider.h>

#include <string>

#include "fuzz/fuzz_common.h"
#include "sim/coco_rle.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const int width = in.ConsumeIntegralInRange<int>(-2, 2000);
  const int height = in.ConsumeIntegralInRange<int>(-2, 2000);
  const std::string counts = in.ConsumeRemainingBytesAsString();
  std::vector<std::uint8_t> mask;
  pomona::fuzz::ExpectClearError([&] { mask = pomona::RleDecode(pomona::RleFromString(counts), width, height); });
  if (mask.empty()) return 0;
  const std::string again = pomona::RleToString(pomona::RleRuns(mask, width, height));
  if (pomona::RleDecode(pomona::RleFromString(again), width, height) != mask) {
    std::fprintf(stderr, "fuzz: an RLE mask does not encode back to itself\n");
    std::abort();
  }
  return 0;
}
