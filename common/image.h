#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace pomona {

// A dense row-major image, row 0 at the top (as OpenCV), `channels` values per pixel.
template <class T>
struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<T> data;

  Image() = default;
  Image(int w, int h, int c = 1, T fill = T()) : width(w), height(h), channels(c) {
    if (w < 0 || h < 0 || c < 1) {
      throw std::invalid_argument("Image: bad size " + std::to_string(w) + " x " +
                                  std::to_string(h) + " x " + std::to_string(c));
    }
    data.assign(static_cast<size_t>(w) * h * c, fill);
  }
  bool empty() const { return data.empty(); }
  T& at(int x, int y, int c = 0) { return data[(static_cast<size_t>(y) * width + x) * channels + c]; }
  const T& at(int x, int y, int c = 0) const {
    return data[(static_cast<size_t>(y) * width + x) * channels + c];
  }
};

}  // namespace pomona
