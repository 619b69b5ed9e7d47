#pragma once

// Fruit detectors: RgbdFrame -> fruit instances (box, mask, score), and the pixels that are
// obstacles for the workspace map (neither fruit nor, when asked, foliage).
//   OracleDetector: reads the simulator's instance ids (for planner testing).
//   ClassicalDetector: colour and depth only, no labels: red-dominant pixels are fruit skin,
//     green-dominant ones foliage; fruit pixels are grouped into connected blobs, background
//     bleeding into a blob is cut by depth, and a blob larger than one apple at its depth is
//     split by k-means on its 3-D points. Green apples look like foliage to it (a known limit
//     of colour segmentation, left for A3N to beat).

#include <memory>
#include <vector>

#include "common/rgbd_frame.h"
#include "common/scenario.h"
#include "perception/types.h"

namespace pomona {

// The median depth (m) of those of `pixels` (indices y * width + x) that have depth; 0 when
// none has. `with_depth`, when given, gets how many have.
double MedianDepth(const RgbdFrame& frame, const std::vector<int>& pixels, size_t* with_depth = nullptr);

class Detector {
 public:
  virtual ~Detector() = default;
  virtual std::vector<Detection> Detect(const RgbdFrame& frame) const = 0;
  // Pixel indices with depth that are obstacles: not in `fruit`, not sky, and not foliage when
  // `ignore_foliage`.
  virtual std::vector<int> ObstaclePixels(const RgbdFrame& frame, const std::vector<Detection>& fruit,
                                          bool ignore_foliage) const = 0;
};

class OracleDetector : public Detector {
 public:
  explicit OracleDetector(int min_pixels) : min_pixels_(min_pixels) {}
  std::vector<Detection> Detect(const RgbdFrame& frame) const override;
  std::vector<int> ObstaclePixels(const RgbdFrame& frame, const std::vector<Detection>& fruit,
                                  bool ignore_foliage) const override;

 private:
  int min_pixels_;
};

class ClassicalDetector : public Detector {
 public:
  explicit ClassicalDetector(int min_pixels) : min_pixels_(min_pixels) {}
  std::vector<Detection> Detect(const RgbdFrame& frame) const override;
  std::vector<int> ObstaclePixels(const RgbdFrame& frame, const std::vector<Detection>& fruit,
                                  bool ignore_foliage) const override;

 private:
  int min_pixels_;
};

}  // namespace pomona
