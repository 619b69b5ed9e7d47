#include "sim/image_io.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <stdexcept>
#include <vector>

#include "common/atomic_file.h"
#include "common/png_file.h"

namespace pomona {
namespace {

// Rows of 8-bit RGB or 16-bit grey (host order) as a PNG, through libpng with one row filter
// for every row: its default tries all five on each row, which costs more than deflate at level
// 1 does. Sub (each byte less the pixel's left neighbour's) for all; run-length deflate for
// the instance ids' long runs.
std::string EncodeRows(const void* data, int w, int h, bool rgb, int strategy) {
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "16-bit rows are swapped from little-endian");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw std::runtime_error("cannot encode PNG: libpng failed to start");
  }
  std::string out;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("cannot encode PNG");
  }
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep bytes, png_size_t n) {
        static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<const char*>(bytes), n);
      },
      nullptr);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), rgb ? 8 : 16,
               rgb ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 1);
  png_set_compression_strategy(png, strategy);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_write_info(png, info);
  if (!rgb) png_set_swap(png);
  const size_t stride = static_cast<size_t>(w) * (rgb ? 3 : 2);
  const auto* row = static_cast<const std::uint8_t*>(data);
  for (int y = 0; y < h; ++y) png_write_row(png, const_cast<png_bytep>(row + y * stride));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

cv::Mat ToBgr(const Image<std::uint8_t>& rgb) {
  cv::Mat view(rgb.height, rgb.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data.data()));
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

Image<std::uint8_t> FromBgr(const cv::Mat& bgr) {
  Image<std::uint8_t> out(bgr.cols, bgr.rows, 3);
  cv::Mat view(bgr.rows, bgr.cols, CV_8UC3, out.data.data());
  cv::cvtColor(bgr, view, cv::COLOR_BGR2RGB);
  return out;
}

cv::Mat ColouriseDepth(const Image<float>& depth) {
  cv::Mat d(depth.height, depth.width, CV_32F, const_cast<float*>(depth.data.data()));
  // Colour the 2nd to 98th percentile of the valid depths, so a far background does not flatten
  // the canopy into one colour.
  std::vector<float> valid;
  for (float z : depth.data) {
    if (z > 0) valid.push_back(z);
  }
  float lo = 0.0f, hi = 1.0f;
  if (!valid.empty()) {
    auto at = [&](double q) {
      auto it = valid.begin() + static_cast<std::ptrdiff_t>(q * (valid.size() - 1));
      std::nth_element(valid.begin(), it, valid.end());
      return *it;
    };
    lo = at(0.02);
    hi = at(0.98);
  }
  if (hi <= lo) hi = lo + 1.0f;
  cv::Mat scaled(d.size(), CV_8U);
  for (int y = 0; y < d.rows; ++y) {
    for (int x = 0; x < d.cols; ++x) {
      const float z = d.at<float>(y, x);
      scaled.at<uchar>(y, x) =
          z > 0 ? cv::saturate_cast<uchar>(255.0f * (hi - std::clamp(z, lo, hi)) / (hi - lo)) : 0;
    }
  }
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), d <= 0);
  return colour;
}

cv::Mat MaskOverlay(const RgbdFrame& f) {
  cv::Mat bgr = ToBgr(f.rgb);
  const Image<std::uint16_t>& ids = f.instances;
  cv::Mat tinted = bgr.clone();
  for (int y = 0; y < ids.height; ++y) {
    for (int x = 0; x < ids.width; ++x) {
      const std::uint16_t id = ids.at(x, y);
      if (id == 0 || id > instance::kMaxFruit) continue;
      // A stable bright colour per fruit.
      const cv::Vec3b c(static_cast<uchar>(60 + (id * 97) % 196), static_cast<uchar>(60 + (id * 57) % 196),
                        static_cast<uchar>(60 + (id * 31) % 196));
      const bool edge = (x > 0 && ids.at(x - 1, y) != id) || (x + 1 < ids.width && ids.at(x + 1, y) != id) ||
                        (y > 0 && ids.at(x, y - 1) != id) || (y + 1 < ids.height && ids.at(x, y + 1) != id);
      cv::Vec3b& p = tinted.at<cv::Vec3b>(y, x);
      p = edge ? c : cv::Vec3b((p[0] + c[0]) / 2, (p[1] + c[1]) / 2, (p[2] + c[2]) / 2);
    }
  }
  return tinted;
}

}  // namespace

std::string EncodePng(const Image<std::uint8_t>& rgb) {
  if (rgb.channels != 3) throw std::invalid_argument("EncodePng: 3 channels expected");
  return EncodeRows(rgb.data.data(), rgb.width, rgb.height, true, Z_DEFAULT_STRATEGY);
}

std::string EncodeDepthPng(const Image<float>& depth) {
  std::vector<std::uint16_t> mm(depth.data.size());
  for (size_t i = 0; i < mm.size(); ++i) {
    const float z = depth.data[i];
    mm[i] = z > 0 ? static_cast<std::uint16_t>(std::min(65535.0f, std::round(z * 1000.0f))) : 0;
  }
  return EncodeRows(mm.data(), depth.width, depth.height, false, Z_DEFAULT_STRATEGY);
}

std::string EncodePng16(const Image<std::uint16_t>& image) {
  return EncodeRows(image.data.data(), image.width, image.height, false, Z_RLE);
}

void WriteRgbPng(const std::string& path, const Image<std::uint8_t>& rgb) {
  WriteFileAtomic(path, EncodePng(rgb));
}
void WriteDepthPng(const std::string& path, const Image<float>& depth) {
  WriteFileAtomic(path, EncodeDepthPng(depth));
}
void WritePng16(const std::string& path, const Image<std::uint16_t>& image) {
  WriteFileAtomic(path, EncodePng16(image));
}

namespace {
cv::Mat DecodePngFile(const std::string& path, int flags) {
  const std::string bytes = ReadPngBytes(path);
  return cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())), flags);
}
}  // namespace

Image<std::uint16_t> ReadPng16(const std::string& path) {
  const cv::Mat m = DecodePngFile(path, cv::IMREAD_UNCHANGED);
  if (m.empty() || m.type() != CV_16U) {
    throw std::runtime_error("cannot read 16-bit PNG '" + path + "'");
  }
  Image<std::uint16_t> out(m.cols, m.rows);
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x) out.at(x, y) = m.at<std::uint16_t>(y, x);
  }
  return out;
}

Image<std::uint8_t> ReadRgbPng(const std::string& path) {
  const cv::Mat m = DecodePngFile(path, cv::IMREAD_COLOR);
  if (m.empty()) throw std::runtime_error("cannot read colour PNG '" + path + "'");
  return FromBgr(m);
}

Image<std::uint8_t> MakeOverlay(const RgbdFrame& f, const Image<float>& depth) {
  cv::Mat out;
  cv::hconcat(MaskOverlay(f), ColouriseDepth(depth), out);
  return FromBgr(out);
}

Image<std::uint8_t> MakeTriptych(const RgbdFrame& f, const Image<float>& depth) {
  cv::Mat masks(f.rgb.height, f.rgb.width, CV_8UC3, cv::Scalar(30, 30, 30));
  const Image<std::uint16_t>& ids = f.instances;
  for (int y = 0; y < ids.height; ++y) {
    for (int x = 0; x < ids.width; ++x) {
      const std::uint16_t id = ids.at(x, y);
      cv::Vec3b c(30, 30, 30);
      if (id >= 1 && id <= instance::kMaxFruit) {
        c = cv::Vec3b(static_cast<uchar>(60 + (id * 97) % 196), static_cast<uchar>(60 + (id * 57) % 196),
                      static_cast<uchar>(60 + (id * 31) % 196));
      } else if (id == instance::kLeaf) {
        c = cv::Vec3b(40, 90, 40);
      } else if (id == instance::kWood || id == instance::kTrellis) {
        c = cv::Vec3b(40, 60, 100);
      } else if (id == instance::kGround) {
        c = cv::Vec3b(50, 50, 50);
      }
      masks.at<cv::Vec3b>(y, x) = c;
    }
  }
  cv::Mat out;
  cv::hconcat(std::vector<cv::Mat>{ToBgr(f.rgb), ColouriseDepth(depth), masks}, out);
  return FromBgr(out);
}

}  // namespace pomona
