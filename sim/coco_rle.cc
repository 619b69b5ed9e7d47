#include "sim/coco_rle.h"

#include <climits>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace pomona {

std::vector<std::uint32_t> RleRuns(const std::vector<std::uint8_t>& mask, int width, int height) {
  std::vector<std::uint32_t> runs;
  std::uint8_t current = 0;
  std::uint32_t run = 0;
  for (int x = 0; x < width; ++x) {
    for (int y = 0; y < height; ++y) {
      const std::uint8_t v = mask[static_cast<size_t>(y) * width + x] ? 1 : 0;
      if (v != current) {
        runs.push_back(run);
        run = 0;
        current = v;
      }
      ++run;
    }
  }
  runs.push_back(run);
  return runs;
}

std::vector<std::uint32_t> RleRunsOf(const std::vector<std::uint16_t>& labels, int width, int height, std::uint16_t id,
                                     int x0, int y0, int x1, int y1) {
  std::vector<std::uint32_t> runs;
  std::uint8_t current = 0;
  std::uint32_t run = 0;
  auto zeros = [&](std::uint32_t n) {  // n pixels outside the mask
    if (n == 0) return;
    if (current != 0) runs.push_back(run), run = 0, current = 0;
    run += n;
  };
  zeros(static_cast<std::uint32_t>(x0) * height);
  for (int x = x0; x <= x1; ++x) {
    zeros(static_cast<std::uint32_t>(y0));
    for (int y = y0; y <= y1; ++y) {
      const std::uint8_t v = labels[static_cast<size_t>(y) * width + x] == id ? 1 : 0;
      if (v != current) {
        runs.push_back(run);
        run = 0;
        current = v;
      }
      ++run;
    }
    zeros(static_cast<std::uint32_t>(height - 1 - y1));
  }
  zeros(static_cast<std::uint32_t>(width - 1 - x1) * height);
  runs.push_back(run);
  return runs;
}

std::string RleToString(const std::vector<std::uint32_t>& runs) {
  std::string s;
  for (size_t i = 0; i < runs.size(); ++i) {
    long long x = runs[i];
    if (i > 2) x -= runs[i - 2];
    bool more = true;
    while (more) {
      int c = static_cast<int>(x & 0x1f);
      x >>= 5;  // arithmetic shift keeps the sign of negative differences
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      s.push_back(static_cast<char>(c + 48));
    }
  }
  return s;
}

std::vector<std::uint32_t> RleFromString(const std::string& s) {
  std::vector<std::uint32_t> runs;
  size_t p = 0;
  while (p < s.size()) {
    long long x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= s.size()) throw std::invalid_argument("RLE string ends mid-number");
      // Seven 5-bit groups hold any difference of two 32-bit runs with its sign; more is not COCO.
      if (k == 7) throw std::invalid_argument("RLE string holds a number of more than 7 groups");
      const int c = s[p++] - 48;
      if (c < 0 || c > 63) throw std::invalid_argument("RLE string holds a bad character");
      x |= static_cast<long long>(c & 0x1f) << (5 * k);
      more = c & 0x20;
      ++k;
      if (!more && (c & 0x10)) x |= static_cast<long long>(~0ULL << (5 * k));  // sign-extend
    }
    if (runs.size() > 2) x += runs[runs.size() - 2];
    if (x < 0) throw std::invalid_argument("RLE string decodes to a negative run");
    if (x > static_cast<long long>(UINT32_MAX)) throw std::invalid_argument("RLE string decodes to a run of over 2^32 pixels");
    runs.push_back(static_cast<std::uint32_t>(x));
  }
  return runs;
}

std::vector<std::uint8_t> RleDecode(const std::vector<std::uint32_t>& runs, int width, int height) {
  if (width < 0 || height < 0) {
    throw std::invalid_argument("RLE mask size " + std::to_string(width) + " x " + std::to_string(height) + " is negative");
  }
  std::vector<std::uint8_t> mask(static_cast<size_t>(width) * height, 0);
  size_t pos = 0;
  std::uint8_t v = 0;
  for (std::uint32_t run : runs) {
    for (std::uint32_t i = 0; i < run; ++i, ++pos) {
      if (pos >= mask.size()) throw std::invalid_argument("RLE runs exceed the image");
      const size_t x = pos / height, y = pos % height;
      mask[y * width + x] = v;
    }
    v ^= 1;
  }
  if (pos != mask.size()) throw std::invalid_argument("RLE runs do not cover the image");
  return mask;
}

}  // namespace pomona
