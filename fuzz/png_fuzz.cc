// PNG depth, mask and colour images (ReadPng16, ReadRgbPng), as datasets and recordings are
// read. A 16-bit image that reads must write and read back the same.

#include <string>

#include "fuzz/fuzz_common.h"
#include "sim/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::filesystem::path file = pomona::fuzz::FreshScratch() / "image.png";
  pomona::fuzz::WriteBytes(file, std::string(reinterpret_cast<const char*>(data), size));
  pomona::fuzz::ExpectClearError([&] { pomona::ReadRgbPng(file.string()); });
  pomona::Image<std::uint16_t> image;
  pomona::fuzz::ExpectClearError([&] { image = pomona::ReadPng16(file.string()); });
  if (image.data.empty()) return 0;
  pomona::WritePng16(file.string(), image);
  if (pomona::ReadPng16(file.string()).data != image.data) {
    std::fprintf(stderr, "fuzz: a 16-bit PNG does not read back as written\n");
    std::abort();
  }
  return 0;
}
