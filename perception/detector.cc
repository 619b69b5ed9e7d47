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

// Pixels with depth, in no fruit detection, for which `obstacle(i)` holds.
template <class Pred>
std::vector<int> ObstaclesWhere(const RgbdFrame& frame, const std::vector<Detection>& fruit, Pred obstacle) {
  std::vector<bool> taken(frame.depth.data.size(), false);
  for (const Detection& d : fruit) {
    for (int i : d.pixels) taken[i] = true;
  }
  std::vector<int> out;
  for (size_t i = 0; i < taken.size(); ++i) {
    if (!taken[i] && frame.depth.data[i] > 0.0f && obstacle(i)) out.push_back(static_cast<int>(i));
  }
  return out;
}

// Hue (deg), saturation and value (0 - 1) of an sRGB pixel.
void Hsv(const std::uint8_t* p, double& h, double& s, double& v) {
  const double r = p[0] / 255.0, g = p[1] / 255.0, b = p[2] / 255.0;
  const double hi = std::max({r, g, b}), lo = std::min({r, g, b}), d = hi - lo;
  v = hi;
  s = hi > 0.0 ? d / hi : 0.0;
  if (d <= 0.0) {
    h = 0.0;
  } else if (hi == r) {
    h = 60.0 * std::fmod((g - b) / d + 6.0, 6.0);
  } else if (hi == g) {
    h = 60.0 * ((b - r) / d + 2.0);
  } else {
    h = 60.0 * ((r - g) / d + 4.0);
  }
}

// Apple skin: saturated red to orange, or the bright yellow ground colour of bicoloured apples
// (bark is orange-brown too, but far less saturated and darker).
bool FruitColoured(const std::uint8_t* p) {
  double h, s, v;
  Hsv(p, h, s, v);
  if (v < 0.2) return false;
  if ((h <= 20.0 || h >= 330.0) && s >= 0.35) return true;  // red
  if (h > 20.0 && h <= 40.0 && s >= 0.5) return true;        // orange blush
  return h > 40.0 && h <= 62.0 && s >= 0.3 && v >= 0.7;      // yellow ground colour
}
// Leaves (and grass): green hues.
bool FoliageColoured(const std::uint8_t* p) {
  double h, s, v;
  Hsv(p, h, s, v);
  return h > 62.0 && h < 180.0 && s >= 0.15;
}

// The sky: bright, pale blue. What depth its pixels have is the sensor's (a silhouette's edge
// spread onto it), not a thing's: 54,000 such pixels in 40 held-out frames, each a sky colour.
// Pale, not grey: sunlit steel wire is as bright but far less blue.
bool SkyColoured(const std::uint8_t* p) {
  double h, s, v;
  Hsv(p, h, s, v);
  return h >= 190.0 && h <= 230.0 && s >= 0.08 && s <= 0.35 && v >= 0.75;
}

}  // namespace

double MedianDepth(const RgbdFrame& frame, const std::vector<int>& pixels, size_t* with_depth) {
  std::vector<float> z;
  z.reserve(pixels.size());
  for (int i : pixels) {
    if (frame.depth.data[i] > 0.0f) z.push_back(frame.depth.data[i]);
  }
  if (with_depth) *with_depth = z.size();
  if (z.empty()) return 0.0;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  return z[z.size() / 2];
}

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
  return ObstaclesWhere(frame, fruit, [&](size_t i) {
    const std::uint16_t id = frame.instances.data[i];
    return id == instance::kWood || id == instance::kTrellis || id == instance::kGround ||
           (id == instance::kLeaf && !ignore_foliage);
  });
}

std::vector<Detection> ClassicalDetector::Detect(const RgbdFrame& frame) const {
  const int w = frame.rgb.width, h = frame.rgb.height;
  cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
  for (int i = 0; i < w * h; ++i) {
    if (FruitColoured(&frame.rgb.data[3 * static_cast<size_t>(i)])) mask.data[i] = 255;
  }
  // Speckle out, then the gaps between a bicoloured apple's blush and ground colour closed.
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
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
    size_t with_depth = 0;
    const double median = MedianDepth(frame, blob, &with_depth);
    if (with_depth < 10) continue;
    std::vector<int> kept;
    for (int i : blob) {
      const float d = frame.depth.data[i];
      if (d > 0.0f && std::abs(d - median) < 2.5 * kAppleRadius) kept.push_back(i);
    }
    if (static_cast<int>(kept.size()) < min_pixels_) continue;
    // Apples touching in the image: one more cluster for every 1.4 typical apple discs (a large
    // apple covers up to 1.3, two partly hidden ones together about 1.4).
    const double disc = M_PI * std::pow(kAppleRadius * k.fx / median, 2);
    const int clusters = std::clamp(1 + static_cast<int>(kept.size() / (1.4 * disc)), 1, 8);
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
  return ObstaclesWhere(frame, fruit, [&](size_t i) {
    const std::uint8_t* p = &frame.rgb.data[3 * i];
    return !FruitColoured(p) && !SkyColoured(p) && !(ignore_foliage && FoliageColoured(p));
  });
}

}  // namespace pomona
