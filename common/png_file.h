#pragma once

// The bytes of a PNG file Pomona reads back (depth, masks, colour), checked before any decoder
// sees them: only PNG is decoded, never another format under a .png name, and never a size
// larger than any camera renders (cameras are at most 4096 x 4096), which a corrupt header would
// make the decoder allocate.

#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>

namespace pomona {

inline constexpr std::uint32_t kMaxPngSide = 4096;

// Throws std::runtime_error naming the path when it cannot be read, is not a PNG file or holds
// an image of a side over kMaxPngSide.
inline std::string ReadPngBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read image '" + path + "'");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  // A 4096 x 4096 RGB image of 16 bits a channel is 96 MiB unpacked; no PNG of one is bigger.
  if (size < 0 || size > (std::streamoff{1} << 28)) {
    throw std::runtime_error("'" + path + "' is no image Pomona wrote: " + std::to_string(size) + " bytes");
  }
  in.seekg(0);
  std::string bytes(static_cast<size_t>(size), '\0');
  in.read(bytes.data(), size);
  if (!in) throw std::runtime_error("cannot read image '" + path + "'");
  static const char kSignature[] = "\x89PNG\r\n\x1a\n";
  // Signature (8), IHDR length and type (8), width and height (4 + 4, big-endian).
  if (bytes.size() < 24 || bytes.compare(0, 8, kSignature, 8) != 0 || bytes.compare(12, 4, "IHDR") != 0) {
    throw std::runtime_error("'" + path + "' is not a PNG file");
  }
  auto side = [&](size_t at) {
    std::uint32_t v = 0;
    for (size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<std::uint8_t>(bytes[at + k]);
    return v;
  };
  if (side(16) > kMaxPngSide || side(20) > kMaxPngSide) {
    throw std::runtime_error("'" + path + "' is a PNG of " + std::to_string(side(16)) + " x " +
                             std::to_string(side(20)) + " px, over the " + std::to_string(kMaxPngSide) +
                             " px a side of any camera");
  }
  return bytes;
}

}  // namespace pomona
