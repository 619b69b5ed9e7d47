#include "perception/a3n/a3n_perception.h"

#include <dlfcn.h>
#include <malloc.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/edge_filter.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <thread>

#include "common/robot_model.h"
#include "perception/a3n/grasp_net.h"
#include "perception/a3n/rpn_net.h"

namespace pomona::a3n {

void TuneTorchForCpu(int threads) {
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, INT_MAX);
  // libtorch's own pool runs the matrix products side by side; OpenBLAS's threads under each
  // of them would put four threads on two cores, which spin and yield for half the network's
  // time. OpenBLAS reads OPENBLAS_NUM_THREADS once, as it loads (before main), so a running
  // process sets its count through the library's call, found at run time: libtorch may link
  // another BLAS, which has no such call and needs none.
  setenv("OPENBLAS_NUM_THREADS", "1", 0);  // for the processes this one starts
  using SetThreads = void (*)(int);
  if (auto* set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
  if (threads > 0) torch::set_num_threads(threads);
}

std::string DefaultRpnModel() { return AssetPath("models/a3n_rpn.pt"); }
std::string DefaultGraspModel() { return AssetPath("models/a3n_grasp.pt"); }

struct A3nDetector::Impl {
  RpnNet net{nullptr};
  double score_threshold;
  int min_pixels;
  int refine_px;
  ClassicalDetector colours{1};
};

A3nDetector::A3nDetector(const std::string& path, double score_threshold, int min_pixels, int refine_px)
    : impl_(std::make_unique<Impl>()) {
  impl_->net = LoadRpn(path);
  FuseForInference(impl_->net);
  ToChannelsLast(*impl_->net);
  impl_->score_threshold = score_threshold;
  impl_->min_pixels = min_pixels;
  impl_->refine_px = refine_px;
}
A3nDetector::~A3nDetector() = default;

std::vector<Detection> A3nDetector::Detect(const RgbdFrame& frame) const {
  // A pixel is the fruit's where its mask reads at least 0.4 (the validation split's first 150
  // frames, stage-3 weights, mask IoU / F1: 0.3 0.700 / 0.874, 0.4 0.717 / 0.870, 0.45 0.719 /
  // 0.864, 0.5 0.715 / 0.857; a detection needs min_pixels of them).
  constexpr float kMaskThreshold = 0.4f;
  // The guided filter that refines the masks (below): its guide is the frame's colour in CIELAB,
  // lightness / 100 and the red-green and blue-yellow axes / kChroma, so that chroma, which
  // tells fruit from leaf and bark, weighs most; kRefineEps is its regularisation in those units,
  // and a refined pixel is the fruit's from kRefinedThreshold. Validation as above, stage-4
  // weights, mask IoU (0.741 unrefined): the RGB guide (0 - 1) at radius 8 px, eps 0.005, 0.809
  // (4 px 0.794, 12 px 0.808, 16 px 0.794; eps 0.002 0.803, 0.01 0.802; threshold 0.35 0.817, 0.45
  // 0.792); lightness and chroma both / 100 0.826, chroma / 50 0.844, at threshold 0.35 and eps
  // 0.01 0.847, and at 12 px 0.860 (6 px 0.832, 16 px 0.856); chroma / 25 0.870 at 12 px (eps
  // 0.005 0.872, 0.02 0.866; 16 px 0.863; threshold 0.3 0.870), / 15 0.873 (10 px 0.867), / 10
  // 0.874. Boxes, so F1, are the same throughout.
  constexpr double kChroma = 10.0, kRefineEps = 0.01;
  constexpr float kRefinedThreshold = 0.35f;
  const int refine = impl_->refine_px;
  constexpr double kLargestRadius = 0.045;  // m (FACTS: apples, up to 90 mm across)
  torch::NoGradGuard guard;
  const int w = frame.rgb.width, h = frame.rgb.height, s = impl_->net->config().input_size;
  cv::Mat rgb(h, w, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data.data())), img;
  cv::resize(rgb, img, {s, s}, 0, 0, cv::INTER_AREA);
  const double tone = impl_->net->config().input_tone;
  const torch::Tensor x = Normalise(torch::from_blob(img.data, {s, s, 3}, torch::kUInt8), tone)
                              .unsqueeze(0)
                              .contiguous(torch::MemoryFormat::ChannelsLast);
  const RpnOutput out = impl_->net->forward(x);
  const double sx = static_cast<double>(w) / s, sy = static_cast<double>(h) / s;
  // Each detection's box in the frame, and round it the margin the guided filter reads.
  struct Candidate {
    const RpnDetection* net;
    torch::Tensor logits;  // contiguous
    int x0, x1, y0, y1, ex0, ex1, ey0, ey1;
  };
  const std::vector<RpnDetection> decoded = Decode(out, 0, impl_->net->anchors(), impl_->score_threshold);
  std::vector<Candidate> candidates;
  const int pad = refine > 0 ? refine + 1 : 0;
  for (const RpnDetection& d : decoded) {
    Candidate c{&d, d.mask_logits.contiguous(), 0, 0, 0, 0, 0, 0, 0, 0};
    c.x0 = std::clamp(static_cast<int>(d.x1 * sx), 0, w - 1), c.x1 = std::clamp(static_cast<int>(d.x2 * sx + 1), 0, w);
    c.y0 = std::clamp(static_cast<int>(d.y1 * sy), 0, h - 1), c.y1 = std::clamp(static_cast<int>(d.y2 * sy + 1), 0, h);
    if (c.x1 <= c.x0 || c.y1 <= c.y0) continue;
    c.ex0 = std::max(0, c.x0 - pad), c.ex1 = std::min(w, c.x1 + pad);
    c.ey0 = std::max(0, c.y0 - pad), c.ey1 = std::min(h, c.y1 + pad);
    candidates.push_back(std::move(c));
  }
  // One candidate's mask, or nothing: the work of each is its own (its crop of the frame, its
  // guide, its filter), so the candidates are shared out among OpenCV's threads (the network's
  // pool is idle by now) and kept in their order.
  auto assemble = [&](const Candidate& c) -> std::optional<Detection> {
    const int x0 = c.x0, x1 = c.x1, y0 = c.y0, y1 = c.y1, ex0 = c.ex0, ex1 = c.ex1, ey0 = c.ey0, ey1 = c.ey1;
    // The mask logits (prototype resolution, a quarter of the input) sampled bilinearly at the
    // frame's pixels inside the net's box only: that is the crop. The detection's box is the
    // net's (what it was trained to give: the visible mask's box), not the mask's extent.
    const int mh = static_cast<int>(c.logits.size(0)), mw = static_cast<int>(c.logits.size(1));
    const float* mp = c.logits.data_ptr<float>();
    auto at = [&](int u, int v) { return mp[std::clamp(v, 0, mh - 1) * mw + std::clamp(u, 0, mw - 1)]; };
    const double ku = static_cast<double>(mw) / w, kv = static_cast<double>(mh) / h;
    // The probabilities over the box and its margin.
    cv::Mat prob(ey1 - ey0, ex1 - ex0, CV_32F);
    for (int y = ey0; y < ey1; ++y) {
      const double v = (y + 0.5) * kv - 0.5;
      const int vi = static_cast<int>(std::floor(v));
      const double fv = v - vi;
      float* row = prob.ptr<float>(y - ey0);
      for (int x = ex0; x < ex1; ++x) {
        const double u = (x + 0.5) * ku - 0.5;
        const int ui = static_cast<int>(std::floor(u));
        const double fu = u - ui;
        const double logit = (1 - fv) * ((1 - fu) * at(ui, vi) + fu * at(ui + 1, vi)) +
                             fv * ((1 - fu) * at(ui, vi + 1) + fu * at(ui + 1, vi + 1));
        row[x - ex0] = static_cast<float>(1.0 / (1.0 + std::exp(-logit)));
      }
    }
    auto mask_of = [&](const cv::Mat& p, float threshold) {
      std::vector<int> px;
      for (int y = y0; y < y1; ++y) {
        const float* row = p.ptr<float>(y - ey0);
        for (int x = x0; x < x1; ++x) {
          if (row[x - ex0] >= threshold) px.push_back(y * w + x);
        }
      }
      return px;
    };
    // What a coarse mask spills onto beside the fruit lies at another depth: pixels more than
    // the largest apple's radius from the mask's median depth are left out, those without depth
    // kept (the model card has the measurements).
    auto depth_trimmed = [&](std::vector<int> px) {
      const double median = MedianDepth(frame, px);
      if (median > 0.0) {
        px.erase(std::remove_if(px.begin(), px.end(),
                                [&](int i) {
                                  const float z = frame.depth.data[static_cast<size_t>(i)];
                                  return z > 0.0f && std::abs(z - median) >= kLargestRadius;
                                }),
                 px.end());
      }
      return px;
    };
    // Whether there is a fruit is the net's mask's call (min_pixels of it, before any trim).
    const std::vector<int> net_mask = mask_of(prob, kMaskThreshold);
    if (static_cast<int>(net_mask.size()) < impl_->min_pixels) return std::nullopt;
    Detection det;
    det.score = c.net->score;
    if (refine > 0) {
      // The edges of the colour image sharpen the quarter-resolution mask: the probabilities
      // through a guided filter with the frame's colours as the guide. A refined mask of fewer
      // than min_pixels (a sliver of a fruit behind leaves, which the filter can wash out) is
      // not taken.
      cv::Mat guide, refined;
      rgb(cv::Rect(ex0, ey0, ex1 - ex0, ey1 - ey0)).convertTo(guide, CV_32FC3, 1.0 / 255.0);
      cv::cvtColor(guide, guide, cv::COLOR_RGB2Lab);
      cv::multiply(guide, cv::Scalar(1.0 / 100.0, 1.0 / kChroma, 1.0 / kChroma), guide);
      cv::ximgproc::guidedFilter(guide, prob, refined, refine, kRefineEps);
      det.pixels = depth_trimmed(mask_of(refined, kRefinedThreshold));
    }
    if (static_cast<int>(det.pixels.size()) < impl_->min_pixels) det.pixels = depth_trimmed(net_mask);
    det.box = {x0, y0, x1 - x0, y1 - y0};
    return det;
  };
  std::vector<std::optional<Detection>> assembled(candidates.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(candidates.size())), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) assembled[static_cast<size_t>(k)] = assemble(candidates[static_cast<size_t>(k)]);
  });
  std::vector<Detection> dets;
  for (auto& d : assembled) {
    if (d) dets.push_back(std::move(*d));
  }
  return dets;
}

std::vector<int> A3nDetector::ObstaclePixels(const RgbdFrame& frame, const std::vector<Detection>& fruit,
                                             bool ignore_foliage) const {
  return impl_->colours.ObstaclePixels(frame, fruit, ignore_foliage);
}

struct A3nGraspEstimator::Impl {
  GraspNet net{nullptr};
};

A3nGraspEstimator::A3nGraspEstimator(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->net = LoadGrasp(path);
}
A3nGraspEstimator::~A3nGraspEstimator() = default;

bool A3nGraspEstimator::UsesFoliage() const { return impl_->net->config().foliage_points > 0; }

GraspEstimate A3nGraspEstimator::Estimate(const GraspInput& in) { return EstimateAll({in})[0]; }

std::vector<GraspEstimate> A3nGraspEstimator::EstimateAll(const std::vector<GraspInput>& inputs) {
  std::vector<GraspEstimate> estimates(inputs.size());
  std::vector<GraspPoints> points;
  std::vector<size_t> of;  // the input of each prepared point set
  for (size_t k = 0; k < inputs.size(); ++k) {
    const GraspInput& in = inputs[k];
    const Eigen::Isometry3d X_CW = in.frame->X_WC.inverse();
    std::vector<Eigen::Vector3d> fruit_C, env_C, foliage_C;
    for (const auto& p : in.fruit_W) fruit_C.push_back(X_CW * p);
    for (const auto& p : in.obstacles_W) env_C.push_back(X_CW * p);
    for (const auto& p : in.foliage_W) foliage_C.push_back(X_CW * p);
    GraspPoints g = PrepareGraspPoints(fruit_C, env_C, impl_->net->config(), nullptr, foliage_C);
    if (!g.fruit.defined()) continue;
    points.push_back(std::move(g));
    of.push_back(k);
  }
  if (points.empty()) return estimates;
  // The net's answer changes in its last bits with libtorch's thread count, and `run --jobs J`
  // gives each worker its own share of the cores: so that an episode is the same whatever J,
  // the net runs on one libtorch thread, always. The count is per OS thread, so it runs on a
  // thread of its own and the caller's (the RPN's) stays as it is. A frame's fruit go through
  // in batches: one fruit is many small operations, which a batch shares (per fruit 2.7 ms
  // alone, 2.0 ms in eights, no less in 32s: pomona_bench_a3n); up to 8, so that the
  // activations held do not grow with the fruit in view.
  constexpr size_t kBatch = 8;
  std::vector<torch::Tensor> centre_cm, euler;
  std::thread worker([&] {
    torch::set_num_threads(1);
    torch::NoGradGuard guard;
    for (size_t b = 0; b < points.size(); b += kBatch) {
      std::vector<torch::Tensor> fruit, env, foliage;
      for (size_t j = b; j < std::min(points.size(), b + kBatch); ++j) {
        fruit.push_back(points[j].fruit);
        env.push_back(points[j].env);
        if (points[j].foliage.defined()) foliage.push_back(points[j].foliage);
      }
      const GraspOutput out = impl_->net->forward(torch::stack(fruit), torch::stack(env),
                                                  foliage.empty() ? torch::Tensor() : torch::stack(foliage));
      centre_cm.push_back(out.centre_cm);
      euler.push_back(out.euler);
    }
  });
  worker.join();
  const torch::Tensor centres = torch::cat(centre_cm).contiguous(), eulers = torch::cat(euler).contiguous();
  const auto c = centres.accessor<float, 2>();
  const auto a = eulers.accessor<float, 2>();
  for (size_t j = 0; j < points.size(); ++j) {
    const GraspPoints& g = points[j];
    const GraspInput& in = inputs[of[j]];
    GraspEstimate& e = estimates[of[j]];
    const Eigen::Matrix3d R_CV = g.R_VC.transpose();
    // The centre lies about a radius behind the centroid of the fruit's visible points; the net
    // knows no such bound, and on a few far, sparse point sets with 40 % of them removed or
    // replaced it answered metres (the held-out robustness table, 1.3 - 1.6 m). Longer offsets
    // are cut to kMaxCentreOffset.
    const auto jj = static_cast<int64_t>(j);
    Eigen::Vector3d offset = Eigen::Vector3d(c[jj][0], c[jj][1], c[jj][2]) * 0.01;
    if (offset.norm() > kMaxCentreOffset) offset *= kMaxCentreOffset / offset.norm();
    const Eigen::Vector3d centre_C = g.centroid_C + R_CV * offset;
    e.ok = true;
    e.centre_W = in.frame->X_WC * centre_C;
    e.approach_W = (in.frame->X_WC.linear() * R_CV * ApproachFromEuler(a[jj][0], a[jj][1])).normalized();
    double r = 0.0;
    for (const auto& p : in.fruit_W) r += (p - e.centre_W).norm();
    e.radius = r / static_cast<double>(in.fruit_W.size());
    DescribeView(*in.frame, e);
  }
  return estimates;
}

}  // namespace pomona::a3n
