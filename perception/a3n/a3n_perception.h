#pragma once

// A3N behind the perception interfaces: the region proposal network as a Detector and the
// grasp network as a GraspEstimator (`perception.kind: a3n`). No torch in this header.

#include <memory>
#include <string>

#include "perception/detector.h"
#include "perception/grasp_estimator.h"

namespace pomona::a3n {

// The settings that matter for libtorch on a CPU (docs/a3n.md), before the first
// network is made: freed tensors' pages kept (no mmap, no trimming), one OpenBLAS thread beside
// libtorch's own, `threads` libtorch threads (0: as they are).
void TuneTorchForCpu(int threads);

// The committed default weights, assets/models/a3n_rpn.pt and a3n_grasp.pt.
std::string DefaultRpnModel();
std::string DefaultGraspModel();

class A3nDetector : public Detector {
 public:
  // Throws std::runtime_error naming the file when the model is missing or unusable.
  // refine_px: the radius of the guided filter that fits the masks to the colour image's edges
  // (0: the network's masks as they are).
  A3nDetector(const std::string& model_path, double score_threshold, int min_pixels, int refine_px);
  ~A3nDetector() override;
  // The frame is resized to the network's square input; boxes and masks are mapped back.
  std::vector<Detection> Detect(const RgbdFrame& frame) const override;
  // Depth pixels outside the detections and the sky; foliage (when ignored) by colour, as the
  // classical detector tells it.
  std::vector<int> ObstaclePixels(const RgbdFrame& frame, const std::vector<Detection>& fruit,
                                  bool ignore_foliage) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// m: the longest centre offset from the fruit points' centroid the grasp estimator believes.
constexpr double kMaxCentreOffset = 0.08;

class A3nGraspEstimator : public GraspEstimator {
 public:
  explicit A3nGraspEstimator(const std::string& model_path);
  ~A3nGraspEstimator() override;
  GraspEstimate Estimate(const GraspInput& input) override;
  // A forward pass for each batch of up to 8 inputs' points.
  std::vector<GraspEstimate> EstimateAll(const std::vector<GraspInput>& inputs) override;
  bool UsesFoliage() const override;  // a net with a foliage subnet

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pomona::a3n
