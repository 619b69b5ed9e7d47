#include "common/png_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace pomona {
namespace {

namespace fs = std::filesystem;

std::string Header(std::uint32_t width, std::uint32_t height) {
  std::string b("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
  for (std::uint32_t v : {width, height})
    for (int k = 3; k >= 0; --k) b.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  return b + std::string("\x10\0\0\0", 4);
}

std::string Thrown(const std::string& path) {
  try {
    ReadPngBytes(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// Found by the png fuzz target: any format OpenCV knows was decoded under a .png name, and a
// header's size was allocated before a byte of the image was checked.
TEST(PngFileTest, OnlyPngsOfACamerasSizeReachTheDecoder) {
  const fs::path dir = fs::path(::testing::TempDir()) / "pomona_png_file";
  fs::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return (dir / name).string();
  };
  EXPECT_EQ(ReadPngBytes(write("ok.png", Header(4096, 3))).size(), 28u);
  EXPECT_NE(Thrown(write("wide.png", Header(4097, 3))).find("4097 x 3 px, over the 4096"), std::string::npos);
  EXPECT_NE(Thrown(write("tall.png", Header(2, 100000))).find("over the 4096"), std::string::npos);
  EXPECT_NE(Thrown(write("gif.png", "GIF89a\x04\x00\x03\x00 a gif")).find("is not a PNG file"), std::string::npos);
  EXPECT_NE(Thrown(write("short.png", "\x89PNG")).find("is not a PNG file"), std::string::npos);
  EXPECT_NE(Thrown((dir / "missing.png").string()).find("cannot read image"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pomona
