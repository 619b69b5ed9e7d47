#include "perception/a3n/evaluation.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>
#include <utility>

#include "common/grasp_geometry.h"
#include "perception/point_cloud.h"

namespace pomona::a3n {

namespace {

// The bounding box of non-empty `points`, grown by 3 cm: where outliers are drawn.
std::pair<Eigen::Vector3d, Eigen::Vector3d> OutlierBox(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return {lo.array() - 0.03, hi.array() + 0.03};
}

Eigen::Vector3d UniformIn(const std::pair<Eigen::Vector3d, Eigen::Vector3d>& box, Rng& rng) {
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) p[k] = rng.Uniform(box.first[k], box.second[k]);
  return p;
}

}  // namespace

std::vector<Eigen::Vector3d> Degrade(const std::vector<Eigen::Vector3d>& points, double missing, double outliers,
                                     Rng& rng) {
  std::vector<Eigen::Vector3d> kept;
  for (const auto& p : points)
    if (!rng.Bernoulli(missing)) kept.push_back(p);
  if (kept.empty() || outliers <= 0) return kept;
  const auto box = OutlierBox(kept);
  for (auto& p : kept) {
    if (rng.Bernoulli(outliers)) p = UniformIn(box, rng);
  }
  return kept;
}

std::vector<Eigen::Vector3d> WithScatteredPoints(std::vector<Eigen::Vector3d> points, int count, Rng& rng) {
  if (points.empty() || count <= 0) return points;
  const auto box = OutlierBox(points);
  for (int i = 0; i < count; ++i) points.push_back(UniformIn(box, rng));
  return points;
}

bool IsGraspObstacle(const RgbdFrame& f, int pixel) {
  const std::uint16_t id = f.instances.data[static_cast<size_t>(pixel)];
  return id > instance::kMaxFruit && id != instance::kLeaf && id != instance::kRobot &&
         f.depth.data[static_cast<size_t>(pixel)] > 0;
}

LabelledPixels SplitPixels(const RgbdFrame& f) {
  LabelledPixels out;
  for (int p = 0; p < f.rgb.width * f.rgb.height; ++p) {
    const std::uint16_t id = f.instances.data[static_cast<size_t>(p)];
    if (id >= 1 && id <= instance::kMaxFruit) out.fruit[id].push_back(p);
    else if (IsGraspObstacle(f, p)) out.obstacles.push_back(p);
    else if (id == instance::kLeaf && f.depth.data[static_cast<size_t>(p)] > 0) out.foliage.push_back(p);
  }
  out.obstacles = DepthConsistent(f, out.obstacles);
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;

double BoxIou(const std::array<int, 4>& a, const std::array<int, 4>& b) {
  const int x0 = std::max(a[0], b[0]), y0 = std::max(a[1], b[1]);
  const int x1 = std::min(a[0] + a[2], b[0] + b[2]), y1 = std::min(a[1] + a[3], b[1] + b[3]);
  const double inter = std::max(0, x1 - x0) * static_cast<double>(std::max(0, y1 - y0));
  const double uni = static_cast<double>(a[2]) * a[3] + static_cast<double>(b[2]) * b[3] - inter;
  return uni > 0 ? inter / uni : 0.0;
}

struct Accum {
  double c2 = 0, o2 = 0;
  int n = 0;
  void Add(double c_cm, double o_deg) { c2 += c_cm * c_cm, o2 += o_deg * o_deg, ++n; }
  RmsePair Get() const { return n ? RmsePair{std::sqrt(c2 / n), std::sqrt(o2 / n), n} : RmsePair{}; }
};

constexpr std::array<const char*, 4> kOcclusionBins = {"0-25", "25-50", "50-75", "75-100"};

size_t OcclusionBin(double hidden) { return static_cast<size_t>(std::clamp(hidden * 4.0, 0.0, 3.0)); }

double RecallInBin(const MethodMetrics& m, size_t bin) {
  const int n = m.labelled_by_occlusion[bin];
  return n ? static_cast<double>(m.detected_by_occlusion[bin]) / n : 0.0;
}

nlohmann::json RecallByOcclusionJson(const MethodMetrics& m) {
  nlohmann::json j;
  for (size_t b = 0; b < kOcclusionBins.size(); ++b) {
    j[kOcclusionBins[b]] = {{"recall", RecallInBin(m, b)},
                            {"detected", m.detected_by_occlusion[b]},
                            {"labelled", m.labelled_by_occlusion[b]}};
  }
  return j;
}

const std::vector<std::pair<std::string, std::pair<double, double>>>& Levels() {
  static const std::vector<std::pair<std::string, std::pair<double, double>>> levels = {
      {"none", {0.0, 0.0}},        {"missing_10", {0.1, 0.0}},  {"missing_20", {0.2, 0.0}},  {"missing_40", {0.4, 0.0}},
      {"outliers_10", {0.0, 0.1}}, {"outliers_20", {0.0, 0.2}}, {"outliers_40", {0.0, 0.4}}};
  return levels;
}

// Precision, recall, F1 and mean mask IoU from the counts.
void Finish(ConditionMetrics& c) {
  const int tp = c.true_positives;
  c.precision = tp + c.false_positives > 0 ? static_cast<double>(tp) / (tp + c.false_positives) : 0.0;
  c.recall = tp + c.false_negatives > 0 ? static_cast<double>(tp) / (tp + c.false_negatives) : 0.0;
  c.f1 = c.precision + c.recall > 0 ? 2 * c.precision * c.recall / (c.precision + c.recall) : 0.0;
  c.iou_mask = tp > 0 ? c.iou_sum / tp : 0.0;
}

}  // namespace

MethodMetrics Evaluate(const DatasetReader& data, const std::vector<int>& all_frames, const Detector& detector,
                       GraspEstimator& estimator, const EvalOptions& o, const std::function<void(int, int)>& progress) {
  std::vector<int> frames = all_frames;
  if (o.max_frames > 0 && frames.size() > static_cast<size_t>(o.max_frames)) frames.resize(static_cast<size_t>(o.max_frames));
  size_t total_fruit = 0;
  for (int i : frames) total_fruit += data.Label(i).fruits.size();
  const size_t stride = std::max<size_t>(1, (total_fruit + o.max_fruit - 1) / std::max(1, o.max_fruit));
  const size_t robust_stride = std::max<size_t>(1, (total_fruit + o.robustness_fruit - 1) / std::max(1, o.robustness_fruit));

  MethodMetrics m;
  Accum near, far, all;
  std::map<std::string, Accum> robust, robust_04, robust_08;
  ConditionMetrics totals;
  double rpn_ms = 0, grasp_ms = 0;
  int grasp_calls = 0;
  size_t fruit_index = 0;
  Rng rng(o.seed, "eval_degrade");
  std::set<size_t> example_at;
  for (int k = 0; k < o.examples && !frames.empty(); ++k) example_at.insert(k * frames.size() / static_cast<size_t>(o.examples));
  int done = 0;
  for (size_t position = 0; position < frames.size(); ++position) {
    const int index = frames[position];
    ExampleFrame* example = nullptr;
    if (example_at.count(position)) {
      m.examples.push_back({index, {}, {}, {}});
      example = &m.examples.back();
    }
    const RgbdFrame f = data.LoadFrame(index);
    const FrameLabel& label = data.Label(index);
    const int npix = f.rgb.width * f.rgb.height;
    LabelledPixels pixels = SplitPixels(f);

    // Detection.
    const auto t0 = Clock::now();
    std::vector<Detection> dets = detector.Detect(f);
    rpn_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    std::sort(dets.begin(), dets.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
    std::vector<bool> matched(label.fruits.size(), false);
    std::vector<std::uint8_t> mark(static_cast<size_t>(npix), 0);
    ConditionMetrics frame_counts;
    frame_counts.frames = 1;
    for (const Detection& d : dets) {
      int best = -1;
      double best_iou = 0.5;
      for (size_t g = 0; g < label.fruits.size(); ++g) {
        if (matched[g]) continue;
        const double iou = BoxIou(d.box, label.fruits[g].box);
        if (iou > best_iou) best_iou = iou, best = static_cast<int>(g);
      }
      if (example) {
        example->detections.push_back(d);
        example->match.push_back(best);
      }
      if (best < 0) {
        ++frame_counts.false_positives;
        continue;
      }
      matched[static_cast<size_t>(best)] = true;
      ++frame_counts.true_positives;
      const std::vector<int>& tp = pixels.fruit[label.fruits[static_cast<size_t>(best)].id];
      for (int p : tp) mark[static_cast<size_t>(p)] = 1;
      int inter = 0;
      for (int p : d.pixels) inter += mark[static_cast<size_t>(p)];
      for (int p : tp) mark[static_cast<size_t>(p)] = 0;
      const double uni = static_cast<double>(tp.size() + d.pixels.size() - inter);
      frame_counts.iou_sum += uni > 0 ? inter / uni : 0.0;
    }
    for (size_t g = 0; g < label.fruits.size(); ++g) {
      frame_counts.false_negatives += matched[g] ? 0 : 1;
      const size_t bin = OcclusionBin(1.0 - label.fruits[g].visible_fraction);
      ++m.labelled_by_occlusion[bin];
      m.detected_by_occlusion[bin] += matched[g] ? 1 : 0;
    }
    totals += frame_counts;
    m.by_condition[label.condition] += frame_counts;

    // Grasp estimation on the true masks.
    Points env_W, foliage_W;
    bool env_ready = false;
    for (const FruitLabel& fl : label.fruits) {
      const size_t k = fruit_index++;
      // The distance bins take every fruit in them (a sample of them let a few large errors
      // decide the RMSE); the all-distance figures and the robustness table take a spread sample.
      const bool at_04 = kBin04.Holds(fl.distance_m);
      const bool at_08 = kBin08.Holds(fl.distance_m);
      const bool sampled = k % stride == 0, robustness = k % robust_stride == 0;
      if (!sampled && !robustness && !at_04 && !at_08) continue;
      const std::vector<int>& px = pixels.fruit[fl.id];
      const Points fruit_W = BackProject(f, px);
      if (fruit_W.size() < kMinGraspPoints) continue;
      if (!env_ready) {
        env_W = BackProject(f, pixels.obstacles);
        foliage_W = VoxelDownsample(BackProject(f, pixels.foliage), kFoliageVoxel);
        env_ready = true;
      }
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& p : fruit_W) c += p;
      c /= static_cast<double>(fruit_W.size());
      Detection det;
      det.label = fl.id;
      det.pixels = px;
      det.box = fl.box;
      const Eigen::Vector3d centre_W = f.X_WC * fl.centre_C;
      const Eigen::Vector3d approach_W = f.X_WC.linear() * fl.approach_C;
      GraspEstimate e;
      auto error = [&](const Points& pts, double& c_cm, double& o_deg) {
        GraspInput in{&f, &det, pts, Neighbourhood(env_W, c, 0.3), Neighbourhood(foliage_W, c, 0.3)};
        const auto t1 = Clock::now();
        e = estimator.Estimate(in);
        grasp_ms += std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
        ++grasp_calls;
        if (!e.ok) return false;
        c_cm = (e.centre_W - centre_W).norm() * 100.0;
        o_deg = ApproachAngleDeg(e.approach_W, approach_W);
        return true;
      };
      double c_cm = 0, o_deg = 0;
      if (sampled || at_04 || at_08) {
        if (error(fruit_W, c_cm, o_deg)) {
          if (example) example->grasp[fl.id] = e;
          if (sampled) all.Add(c_cm, o_deg);
          if (at_04) near.Add(c_cm, o_deg);
          if (at_08) far.Add(c_cm, o_deg);
        } else {
          ++m.grasp_failures;
        }
      }
      std::map<std::string, Accum>* bin = at_04 ? &robust_04 : at_08 ? &robust_08 : nullptr;
      if (robustness || bin) {
        for (const auto& [name, level] : Levels()) {
          const Points degraded = Degrade(fruit_W, level.first, level.second, rng);
          if (!error(degraded, c_cm, o_deg)) continue;
          if (robustness) robust[name].Add(c_cm, o_deg);
          if (bin) (*bin)[name].Add(c_cm, o_deg);
        }
      }
    }
    if (progress) progress(++done, static_cast<int>(frames.size()));
  }
  Finish(totals);
  for (auto& [name, c] : m.by_condition) Finish(c);
  m.true_positives = totals.true_positives;
  m.false_positives = totals.false_positives;
  m.false_negatives = totals.false_negatives;
  m.precision = totals.precision;
  m.recall = totals.recall;
  m.f1 = totals.f1;
  m.iou_mask = totals.iou_mask;
  m.at_04 = near.Get();
  m.at_08 = far.Get();
  m.all = all.Get();
  for (const auto& [name, a] : robust) m.robustness[name] = a.Get();
  for (const auto& [name, a] : robust_04) m.robustness_at_04[name] = a.Get();
  for (const auto& [name, a] : robust_08) m.robustness_at_08[name] = a.Get();
  m.rpn_ms_per_frame = frames.empty() ? 0.0 : rpn_ms / frames.size();
  m.grasp_ms_per_fruit = grasp_calls ? grasp_ms / grasp_calls : 0.0;
  return m;
}

std::string MetricsJson(const std::map<std::string, MethodMetrics>& methods, const std::string& dataset, int frames) {
  nlohmann::json out{{"dataset", dataset}, {"frames", frames}, {"methods", nlohmann::json::object()}};
  auto robustness_json = [](const std::map<std::string, RmsePair>& levels) {
    nlohmann::json r = nlohmann::json::object();
    for (const auto& [level, v] : levels) {
      r[level] = {{"rmse_centre_cm", v.centre_cm}, {"rmse_orientation_deg", v.orientation_deg}, {"fruit", v.fruit}};
    }
    return r;
  };
  for (const auto& [name, m] : methods) {
    out["methods"][name] = {{"f1", m.f1},
                            {"precision", m.precision},
                            {"recall", m.recall},
                            {"true_positives", m.true_positives},
                            {"false_positives", m.false_positives},
                            {"false_negatives", m.false_negatives},
                            {"iou_mask", m.iou_mask},
                            {"rmse_centre_cm_at_0.4m", m.at_04.centre_cm},
                            {"rmse_orientation_deg_at_0.4m", m.at_04.orientation_deg},
                            {"fruit_at_0.4m", m.at_04.fruit},
                            {"rmse_centre_cm_at_0.8m", m.at_08.centre_cm},
                            {"rmse_orientation_deg_at_0.8m", m.at_08.orientation_deg},
                            {"fruit_at_0.8m", m.at_08.fruit},
                            {"rmse_centre_cm", m.all.centre_cm},
                            {"rmse_orientation_deg", m.all.orientation_deg},
                            {"grasp_fruit", m.all.fruit},
                            {"grasp_failures", m.grasp_failures},
                            {"rpn_ms_per_frame", m.rpn_ms_per_frame},
                            {"grasp_ms_per_fruit", m.grasp_ms_per_fruit},
                            {"robustness", robustness_json(m.robustness)},
                            {"robustness_at_0.4m", robustness_json(m.robustness_at_04)},
                            {"robustness_at_0.8m", robustness_json(m.robustness_at_08)},
                            {"recall_by_occlusion", RecallByOcclusionJson(m)},
                            {"by_condition", nlohmann::json::object()}};
    for (const auto& [condition, c] : m.by_condition) {
      out["methods"][name]["by_condition"][condition] = {
          {"frames", c.frames},         {"f1", c.f1},
          {"precision", c.precision},   {"recall", c.recall},
          {"iou_mask", c.iou_mask},     {"true_positives", c.true_positives},
          {"false_positives", c.false_positives}, {"false_negatives", c.false_negatives}};
    }
  }
  return out.dump(2) + "\n";
}

std::string MetricsMarkdown(const std::map<std::string, MethodMetrics>& methods, const std::string& dataset,
                            int frames) {
  std::ostringstream s;
  char buf[512];
  s << "Dataset `" << dataset << "`, " << frames << " frames.\n\n";
  s << "| method | F1 | precision | recall | mask IoU | centre RMSE 0.4 m (cm) | orient. RMSE 0.4 m (deg) | "
       "centre RMSE 0.8 m (cm) | orient. RMSE 0.8 m (deg) | detect ms/frame | grasp ms/fruit |\n";
  s << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, m] : methods) {
    std::snprintf(buf, sizeof buf, "| %s | %.3f | %.3f | %.3f | %.3f | %.2f | %.1f | %.2f | %.1f | %.1f | %.2f |\n",
                  name.c_str(), m.f1, m.precision, m.recall, m.iou_mask, m.at_04.centre_cm, m.at_04.orientation_deg,
                  m.at_08.centre_cm, m.at_08.orientation_deg, m.rpn_ms_per_frame, m.grasp_ms_per_fruit);
    s << buf;
  }
  s << "\nRecall by the hidden fraction of each labelled fruit (detected / labelled):\n\n| method |";
  for (const char* bin : kOcclusionBins) s << " occlusion " << bin << " % |";
  s << "\n|---|---|---|---|---|\n";
  for (const auto& [name, m] : methods) {
    s << "| " << name << " |";
    for (size_t b = 0; b < kOcclusionBins.size(); ++b) {
      std::snprintf(buf, sizeof buf, " %.3f (%d / %d) |", RecallInBin(m, b), m.detected_by_occlusion[b],
                    m.labelled_by_occlusion[b]);
      s << buf;
    }
    s << '\n';
  }
  // By condition, where the dataset holds more than nominal frames (pomona dataset --conditions).
  bool conditions = false;
  for (const auto& [name, m] : methods) {
    conditions |= m.by_condition.size() > 1 || (m.by_condition.size() == 1 && !m.by_condition.count("nominal"));
  }
  if (conditions) {
    s << "\nDetection by the frames' condition:\n\n| method | condition | frames | F1 | precision | recall | mask IoU |\n"
         "|---|---|---|---|---|---|---|\n";
    for (const auto& [name, m] : methods) {
      for (const auto& [condition, c] : m.by_condition) {
        std::snprintf(buf, sizeof buf, "| %s | %s | %d | %.3f | %.3f | %.3f | %.3f |\n", name.c_str(), condition.c_str(),
                      c.frames, c.f1, c.precision, c.recall, c.iou_mask);
        s << buf;
      }
    }
  }
  s << "\nRobustness (the same fruit at every level; centre RMSE cm / orientation RMSE deg; fruit at the "
       "0.4 m and 0.8 m bins are the grasp rows' own):\n\n| method | distance | fruit |";
  for (const auto& l : Levels()) s << ' ' << l.first << " |";
  s << "\n|---|---|---|";
  for (size_t i = 0; i < Levels().size(); ++i) s << "---|";
  s << '\n';
  for (const auto& [name, m] : methods) {
    for (const auto& [distance, levels] : {std::pair{"all", &m.robustness}, std::pair{"0.4 m", &m.robustness_at_04},
                                           std::pair{"0.8 m", &m.robustness_at_08}}) {
      const auto none = levels->find("none");
      s << "| " << name << " | " << distance << " | " << (none == levels->end() ? 0 : none->second.fruit) << " |";
      for (const auto& l : Levels()) {
        const auto it = levels->find(l.first);
        if (it == levels->end()) {
          s << " - |";
        } else {
          std::snprintf(buf, sizeof buf, " %.2f / %.1f |", it->second.centre_cm, it->second.orientation_deg);
          s << buf;
        }
      }
      s << '\n';
    }
  }
  return s.str();
}

Image<std::uint8_t> DrawExamples(const DatasetReader& data, const std::vector<ExampleFrame>& examples,
                                 const std::string& method) {
  if (examples.empty()) return {};
  const cv::Scalar green(60, 200, 60), red(230, 50, 50), yellow(250, 220, 40), cyan(40, 220, 240),
      white(255, 255, 255);  // RGB
  constexpr int kCaption = 22;  // px above each frame
  std::vector<cv::Mat> tiles;
  for (const ExampleFrame& ex : examples) {
    const RgbdFrame f = data.LoadFrame(ex.index, false);
    const FrameLabel& label = data.Label(ex.index);
    cv::Mat rgb(f.rgb.height, f.rgb.width, CV_8UC3, const_cast<std::uint8_t*>(f.rgb.data.data()));
    cv::Mat tile(f.rgb.height + kCaption, f.rgb.width, CV_8UC3, cv::Scalar(25, 25, 25));
    cv::Mat image = tile(cv::Rect(0, kCaption, f.rgb.width, f.rgb.height));
    rgb.copyTo(image);
    int tp = 0, fp = 0;
    std::vector<bool> found(label.fruits.size(), false);
    for (size_t k = 0; k < ex.detections.size(); ++k) {
      const Detection& d = ex.detections[k];
      const bool hit = ex.match[k] >= 0;
      if (hit) found[static_cast<size_t>(ex.match[k])] = true;
      (hit ? tp : fp)++;
      const cv::Scalar colour = hit ? green : red;
      for (int p : d.pixels) {
        cv::Vec3b& px = image.at<cv::Vec3b>(p / f.rgb.width, p % f.rgb.width);
        for (int ch = 0; ch < 3; ++ch) px[ch] = static_cast<uchar>(0.55 * px[ch] + 0.45 * colour[ch]);
      }
      cv::rectangle(image, cv::Rect(d.box[0], d.box[1], d.box[2], d.box[3]), colour, 1);
      if (!hit) {
        char score[16];
        std::snprintf(score, sizeof score, "%.2f", d.score);
        cv::putText(image, score, cv::Point(d.box[0], std::max(10, d.box[1] - 3)), cv::FONT_HERSHEY_SIMPLEX, 0.35, red, 1,
                    cv::LINE_AA);
      }
    }
    for (size_t g = 0; g < label.fruits.size(); ++g) {
      const std::array<int, 4>& b = label.fruits[g].box;
      if (!found[g]) cv::rectangle(image, cv::Rect(b[0] - 1, b[1] - 1, b[2] + 2, b[3] + 2), yellow, 1);
    }
    // The approach's last 5 cm, projected: where the gripper comes from, to the centre.
    const Eigen::Isometry3d X_CW = f.X_WC.inverse();
    auto line = [&](const Eigen::Vector3d& c_W, const Eigen::Vector3d& a_W, const cv::Scalar& colour, bool dot) {
      const Eigen::Vector3d c = X_CW * c_W, from = X_CW * (c_W - 0.05 * a_W);
      if (c.z() <= 0.01 || from.z() <= 0.01) return;
      const Eigen::Vector2d u = f.intrinsics.Project(c), v = f.intrinsics.Project(from);
      cv::line(image, cv::Point2d(v.x(), v.y()), cv::Point2d(u.x(), u.y()), colour, 1, cv::LINE_AA);
      if (dot) cv::circle(image, cv::Point2d(u.x(), u.y()), 2, colour, cv::FILLED, cv::LINE_AA);
    };
    for (const FruitLabel& fl : label.fruits) {
      const auto e = ex.grasp.find(fl.id);
      if (e == ex.grasp.end()) continue;
      line(f.X_WC * fl.centre_C, f.X_WC.linear() * fl.approach_C, white, false);
      line(e->second.centre_W, e->second.approach_W, cyan, true);
    }
    char caption[160];
    std::snprintf(caption, sizeof caption, "%s, frame %d (%s camera): %d found, %d false, %d missed of %zu", method.c_str(),
                  ex.index, label.camera.c_str(), tp, fp, static_cast<int>(label.fruits.size()) - tp, label.fruits.size());
    cv::putText(tile, caption, cv::Point(6, 15), cv::FONT_HERSHEY_SIMPLEX, 0.45, white, 1, cv::LINE_AA);
    tiles.push_back(tile);
  }
  // Two a row; an odd last one beside a blank of its size.
  std::vector<cv::Mat> rows;
  for (size_t i = 0; i < tiles.size(); i += 2) {
    cv::Mat right = i + 1 < tiles.size() ? tiles[i + 1] : cv::Mat(tiles[i].size(), tiles[i].type(), cv::Scalar(25, 25, 25));
    if (right.size() != tiles[i].size()) cv::resize(right, right, tiles[i].size());
    cv::Mat row;
    cv::hconcat(tiles[i], right, row);
    if (!rows.empty() && row.cols != rows.front().cols) cv::resize(row, row, cv::Size(rows.front().cols, row.rows * rows.front().cols / row.cols));
    rows.push_back(row);
  }
  cv::Mat grid;
  cv::vconcat(rows, grid);
  Image<std::uint8_t> out(grid.cols, grid.rows, 3);
  std::memcpy(out.data.data(), grid.data, out.data.size());
  return out;
}

}  // namespace pomona::a3n
