#pragma once

// The paper's perception metrics on a labelled dataset, for any Detector and GraspEstimator
// (A3N, classical, oracle alike). No torch here.
//
//   detection: a detection is a true positive when its box overlaps a labelled fruit's visible-
//     mask box with IoU above 0.5 (each fruit matched once, best score first); precision, recall,
//     F1; mask IoU is the mean over true positives of the pixel-set IoU with the true mask.
//   grasp: per labelled fruit, the estimator gets the fruit's true-mask depth points and the
//     obstacle depth points within 0.3 m (IsGraspObstacle; so detection errors do not enter), and the
//     leaves' within 0.3 m (for an estimator that uses them); centre error is
//     the distance to the true centre, orientation error the angle between the estimated and the
//     true approach; RMSEs in distance bins 0.25 - 0.55 m ("0.4 m") and 0.65 - 0.95 m ("0.8 m").
//   robustness: the same as is ("none"), with 10 / 20 / 40 % of the fruit points removed, and
//     with 10 / 20 / 40 % of them replaced by outliers uniform in their bounding box grown by
//     3 cm; on one sample of fruit at all distances, and on the grasp metrics' fruit of each
//     distance bin (so its "none" is that bin's RMSE).

#include <Eigen/Core>
#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/rng.h"
#include "perception/a3n/dataset.h"
#include "perception/detector.h"
#include "perception/grasp_estimator.h"

namespace pomona::a3n {

// Whether a labelled frame's pixel is an obstacle for grasp estimation: wood, trellis or ground
// with depth (leaves give way, as in the ground-truth grasp and the harvest loop's map).
bool IsGraspObstacle(const RgbdFrame& frame, int pixel);

// The grasp metrics' distance bins (m from the camera, [lo, hi)) and the fewest depth points a
// fruit needs to be scored.
struct DistanceBin {
  double lo, hi;
  bool Holds(double distance_m) const { return distance_m >= lo && distance_m < hi; }
};
constexpr DistanceBin kBin04{0.25, 0.55}, kBin08{0.65, 0.95};
constexpr size_t kMinGraspPoints = 30;

// A labelled frame's depth pixels by role: each fruit instance's pixels (by id), the grasp
// obstacles' (IsGraspObstacle) whose depth their obstacle neighbours share (DepthConsistent, as
// the harvest loop gives the estimator: run on all of them, the label's own rule lands 20.5 deg
// RMSE from the label at 0.4 m, on these 14.1; pomona_grasp_observability, held-out set), and
// the leaves' with depth, as pixel indices y * width + x.
struct LabelledPixels {
  std::map<int, std::vector<int>> fruit;
  std::vector<int> obstacles, foliage;
};
LabelledPixels SplitPixels(const RgbdFrame& frame);

// Removes `missing` of the points and replaces `outliers` of the rest by points uniform in their
// bounding box grown by 3 cm (fractions in [0, 1)); deterministic in `rng`.
std::vector<Eigen::Vector3d> Degrade(const std::vector<Eigen::Vector3d>& points, double missing, double outliers,
                                     Rng& rng);

// `points` with `count` more, uniform in their bounding box grown by 3 cm: the outliers Degrade
// puts in place of `count` points, for a set thinner than the one they are counted in (the
// grasp net's 5 mm voxels of a fruit's raw depth points, in training).
std::vector<Eigen::Vector3d> WithScatteredPoints(std::vector<Eigen::Vector3d> points, int count, Rng& rng);

struct RmsePair {
  double centre_cm = 0.0, orientation_deg = 0.0;
  int fruit = 0;
};

// A frame kept for pictures: what the method detected there (best score first), the labelled
// fruit each detection matched (an index into the frame's FrameLabel::fruits; -1: a false
// positive), and the estimates of the labelled fruit it estimated (by label id; from their
// true-mask points, as the grasp metrics are).
struct ExampleFrame {
  int index = 0;
  std::vector<Detection> detections;
  std::vector<int> match;
  std::map<int, GraspEstimate> grasp;
};

// Detection figures of the frames written under one condition (sim/dataset_writer.h).
struct ConditionMetrics {
  int frames = 0, true_positives = 0, false_positives = 0, false_negatives = 0;
  double iou_sum = 0, precision = 0, recall = 0, f1 = 0, iou_mask = 0;
  // Adds another's counts (the ratios are computed from the sums afterwards).
  ConditionMetrics& operator+=(const ConditionMetrics& o) {
    frames += o.frames;
    true_positives += o.true_positives;
    false_positives += o.false_positives;
    false_negatives += o.false_negatives;
    iou_sum += o.iou_sum;
    return *this;
  }
};

struct MethodMetrics {
  int true_positives = 0, false_positives = 0, false_negatives = 0;
  double precision = 0, recall = 0, f1 = 0, iou_mask = 0;
  RmsePair at_04, at_08, all;
  int grasp_failures = 0;  // fruit the estimator gave no estimate for (not in the RMSEs)
  // "none", "missing_10", ..., "outliers_40": all distances, and the 0.4 m and 0.8 m bins.
  std::map<std::string, RmsePair> robustness, robustness_at_04, robustness_at_08;
  double rpn_ms_per_frame = 0, grasp_ms_per_fruit = 0;
  // Labelled fruit and those detected, by the hidden fraction of each (occlusion 0 - 25 %,
  // 25 - 50 %, 50 - 75 %, 75 - 100 %): where the misses are.
  std::array<int, 4> labelled_by_occlusion{}, detected_by_occlusion{};
  std::vector<ExampleFrame> examples;  // EvalOptions::examples frames, evenly spread
  std::map<std::string, ConditionMetrics> by_condition;  // the detection figures by frame condition
};

struct EvalOptions {
  int max_frames = 0;        // 0 = every frame of the dataset
  int max_fruit = 3000;      // all-distance grasp metrics on at most this many fruit (evenly spread);
                             // the 0.4 m and 0.8 m bins take every fruit in them
  int robustness_fruit = 600;
  std::uint64_t seed = 1;    // degradation draws
  int examples = 0;          // frames kept in MethodMetrics::examples
};

// Evaluates one method over `frames` of `data`; `progress(done, total)` per frame.
MethodMetrics Evaluate(const DatasetReader& data, const std::vector<int>& frames, const Detector& detector,
                       GraspEstimator& estimator, const EvalOptions& options,
                       const std::function<void(int, int)>& progress = {});

// For a person: the kept frames side by side, two a row, each as the camera saw it with the
// method's detections over it: true positives' masks and boxes green, false positives' red
// (with their scores), the labelled fruit it missed outlined yellow; for each estimated fruit the
// estimated centre and the last 5 cm of the approach in cyan, the labelled approach in white; a
// caption with the frame's counts. Throws std::runtime_error for a frame it cannot read.
Image<std::uint8_t> DrawExamples(const DatasetReader& data, const std::vector<ExampleFrame>& examples,
                                 const std::string& method);

// metrics.json ({"methods": {name: {...}}, ...}) and a Markdown table laid out like the paper's.
std::string MetricsJson(const std::map<std::string, MethodMetrics>& methods, const std::string& dataset, int frames);
std::string MetricsMarkdown(const std::map<std::string, MethodMetrics>& methods, const std::string& dataset, int frames);

}  // namespace pomona::a3n
