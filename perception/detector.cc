#include "perception/detector.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/point_cloud.h"

namespace pomona {
namespace {

constexpr double kAppleRadius = 0.037;  // m, a typical apple (FACTS: apples), for blob sizes

std::array<int, 4> BoxOf(const std::vector<int>& pixels, int width) {
  int x0 = width, y0 = 1 << 30, x1 = -1, y1 = -1;
  for (int i : pixels) {
    x0 = std::min(x0, i % width);
    x1 = std::max(x1, i % width);
    y0 = std::min(y0, i / width);
    y1 = std::max(y1, i / width);
  }
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

std::vector<bool> Taken(const RgbdFrame& frame, const std::vector<Detection>& fruit) {
  std::vector<bool> taken(frame.depth.data.size(), false);
  for (const Detection& d : fruit) {
    for (int i : d.pixels) taken[i] = true;
  }
  return taken;
}

// Colour classes from chromaticity (shading scales all channels alike).
bool FruitColoured(const std::uint8_t* p) {
  return p[0] > 50 && p[0] > 1.5 * p[1] && p[0] > 1.5 * p[2];
}
bool FoliageColoured(const std::uint8_t* p) { return p[1] > 1.1 * p[0] && p[1] > 1.2 * p[2]; }

}  // namespace

std::vector<Detection> OracleDetector::Detect(const RgbdFrame& frame) const {
  std::map<int, std::vector<int>> masks;
  const auto& ids = frame.instances.data;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] >= 1 && ids[i] <= instance::kMaxFruit) masks[ids[i]].push_back(static_cast<int>(i));
  }
  std::vector<Detection> out;
  for (auto& [id, pixels] : masks) {
    if (static_cast<int>(pixels.size()) < min_pixels_) continue;
    Detection d;
    d.box = BoxOf(pixels, frame.instances.width);
    d.pixels = std::move(pixels);
    d.score = 1.0;
    d.label = id;
    out.push_back(std::move(d));
  }
  return out;
}

std::vector<int> OracleDetector::ObstaclePixels(const RgbdFrame& frame, const std::vector<Detection>& fruit,
                                                bool ignore_foliage) const {
  const std::vector<bool> taken = Taken(frame, fruit);
  std::vector<int> out;
  const auto& ids = frame.instances.data;
  for (size_t i = 0; i < ids.size(); ++i) {
    const std::uint16_t id = ids[i];
    if (taken[i] || !(frame.depth.data[i] > 0.0f)) continue;
    if (id == instance::kWood || id == instance::kTrellis || id == instance::kGround ||
        (id == instance::kLeaf && !ignore_foliage)) {
      out.push_back(static_cast<int>(i));
    }
  }
  return out;
}

std::vector<Detection> ClassicalDetector::Detect(const RgbdFrame& frame) const {
  const int w = frame.rgb.width, h = frame.rgb.height;
  cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
  for (int i = 0; i < w * h; ++i) {
    if (FruitColoured(&frame.rgb.data[3 * static_cast<size_t>(i)])) mask.data[i] = 255;
  }
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  cv::Mat labels;
  const int n = cv::connectedComponents(mask, labels, 8, CV_32S);
  std::vector<std::vector<int>> blobs(n);
  for (int i = 0; i < w * h; ++i) {
    const int l = labels.at<int>(i / w, i % w);
    if (l > 0) blobs[l].push_back(i);
  }
  const CameraIntrinsics& k = frame.intrinsics;
  std::vector<Detection> out;
  for (int l = 1; l < n; ++l) {
    std::vector<int>& blob = blobs[l];
    if (static_cast<int>(blob.size()) < min_pixels_) continue;
    // Depth of the blob: its median; pixels far behind or in front of it belong to other things
    // seen through or past the fruit.
    std::vector<float> z;
    for (int i : blob) {
      if (frame.depth.data[i] > 0.0f) z.push_back(frame.depth.data[i]);
    }
    if (z.size() < 10) continue;
    std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
    const double median = z[z.size() / 2];
    std::vector<int> kept;
    for (int i : blob) {
      const float d = frame.depth.data[i];
      if (d > 0.0f && std::abs(d - median) < 2.5 * kAppleRadius) kept.push_back(i);
    }
    if (static_cast<int>(kept.size()) < min_pixels_) continue;
    // Apples touching in the image: as many clusters as apple discs fill the blob.
    const double disc = M_PI * std::pow(kAppleRadius * k.fx / median, 2);
    const int clusters = std::clamp(static_cast<int>(std::lround(kept.size() / (0.8 * disc))), 1, 8);
    std::vector<std::vector<int>> parts(clusters);
    if (clusters == 1) {
      parts[0] = kept;
    } else {
      const Points p = BackProject(frame, kept);
      cv::Mat samples(static_cast<int>(p.size()), 3, CV_32F);
      for (size_t j = 0; j < p.size(); ++j) {
        for (int c = 0; c < 3; ++c) samples.at<float>(static_cast<int>(j), c) = static_cast<float>(p[j][c]);
      }
      cv::Mat assignment;
      cv::theRNG().state = 0x9e3779b97f4a7c15ULL;  // k-means++ seeding, same every call
      cv::kmeans(samples, clusters, assignment,
                 cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-4), 2,
                 cv::KMEANS_PP_CENTERS);
      for (size_t j = 0; j < kept.size(); ++j) parts[assignment.at<int>(static_cast<int>(j))].push_back(kept[j]);
    }
    for (std::vector<int>& part : parts) {
      if (static_cast<int>(part.size()) < min_pixels_) continue;
      Detection d;
      d.box = BoxOf(part, w);
      d.score = std::min(1.0, part.size() / (0.6 * disc));
      d.pixels = std::move(part);
      out.push_back(std::move(d));
    }
  }
  return out;
}

std::vector<int> ClassicalDetector::ObstaclePixels(const RgbdFrame& frame, const std::vector<Detection>& fruit,
                                                   bool ignore_foliage) const {
  const std::vector<bool> taken = Taken(frame, fruit);
  std::vector<int> out;
  for (size_t i = 0; i < frame.depth.data.size(); ++i) {
    if (taken[i] || !(frame.depth.data[i] > 0.0f)) continue;
    const std::uint8_t* p = &frame.rgb.data[3 * i];
    if (FruitColoured(p) || (ignore_foliage && FoliageColoured(p))) continue;
    out.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace pomona
