#include "sim/image_io.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/atomic_file.h"

namespace pomona {
namespace {

// Fast deflate (level 1); `runs` for images of long runs of equal values (instance ids), where
// run-length matching alone compresses about as well in less time.
std::string Encode(const cv::Mat& m, bool runs = false) {
  std::vector<uchar> buf;
  std::vector<int> params{cv::IMWRITE_PNG_COMPRESSION, 1};
  if (runs) params.insert(params.end(), {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE});
  if (!cv::imencode(".png", m, buf, params)) {
    throw std::runtime_error("cannot encode PNG");
  }
  return std::string(buf.begin(), buf.end());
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

std::string EncodePng(const Image<std::uint8_t>& rgb) { return Encode(ToBgr(rgb)); }

std::string EncodeDepthPng(const Image<float>& depth) {
  cv::Mat mm(depth.height, depth.width, CV_16U);
  for (int y = 0; y < depth.height; ++y) {
    for (int x = 0; x < depth.width; ++x) {
      const float z = depth.at(x, y);
      mm.at<std::uint16_t>(y, x) =
          z > 0 ? static_cast<std::uint16_t>(std::min(65535.0f, std::round(z * 1000.0f))) : 0;
    }
  }
  return Encode(mm);
}

std::string EncodePng16(const Image<std::uint16_t>& image) {
  cv::Mat m(image.height, image.width, CV_16U, const_cast<std::uint16_t*>(image.data.data()));
  return Encode(m, true);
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

Image<std::uint16_t> ReadPng16(const std::string& path) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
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
  const cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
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
