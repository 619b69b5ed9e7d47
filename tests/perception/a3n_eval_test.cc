#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "common/assets.h"
#include "perception/a3n/a3n_perception.h"
#include "perception/a3n/dataset.h"
#include "perception/a3n/evaluation.h"
#include "perception/a3n/grasp_net.h"
#include "perception/a3n/grasp_train.h"
#include "perception/point_cloud.h"
#include "sim/dataset_writer.h"

namespace pomona::a3n {
namespace {

namespace fs = std::filesystem;

// Four labelled frames of the quickstart orchard at 320 x 240, written once for the suite, in a
// folder of this process's own: ctest runs each test as a process, side by side with -j.
class A3nEvalTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(
        (fs::temp_directory_path() / ("pomona_a3n_eval_ds_" + std::to_string(::getpid()))).string());
    fs::remove_all(*dir_);
    Scenario s = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/quickstart.yaml");
    s.cameras.base.width = s.cameras.wrist.width = 320;
    s.cameras.base.height = s.cameras.wrist.height = 240;
    DatasetOptions o;
    o.frames = 4;
    o.out = *dir_;
    o.split = {{"train", 0.5}, {"val", 0.5}};
    WriteDataset(s, o);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string* dir_;
};
std::string* A3nEvalTest::dir_ = nullptr;

TEST_F(A3nEvalTest, TheReaderGivesBackTheWrittenFrames) {
  const DatasetReader d(*dir_);
  ASSERT_EQ(d.Frames().size(), 4u);
  EXPECT_EQ(d.Frames("train").size() + d.Frames("val").size(), 4u);
  const RgbdFrame f = d.LoadFrame(1);
  EXPECT_EQ(f.rgb.width, 320);
  EXPECT_EQ(f.camera, d.Label(1).camera);
  ASSERT_FALSE(d.Label(1).fruits.empty());
  // Each label's mask box holds exactly its instance's pixels.
  for (const FruitLabel& fl : d.Label(1).fruits) {
    int n = 0, inside = 0;
    for (int y = 0; y < f.rgb.height; ++y)
      for (int x = 0; x < f.rgb.width; ++x)
        if (f.instances.at(x, y) == fl.id) {
          ++n;
          inside += x >= fl.box[0] && x < fl.box[0] + fl.box[2] && y >= fl.box[1] && y < fl.box[1] + fl.box[3];
        }
    EXPECT_EQ(n, inside);
    EXPECT_EQ(n, fl.visible_pixels);
    EXPECT_GE(fl.grasp_clearance_m, 0.0);  // read back (-1 when absent), capped at 0.1 m
    EXPECT_LE(fl.grasp_clearance_m, 0.1 + 1e-9);
  }
  EXPECT_THROW(DatasetReader(*dir_ + "/rgb"), std::invalid_argument);
  EXPECT_THROW(d.LoadFrame(7), std::out_of_range);
}

// Found by the dataset fuzz target: a manifest without its frame count, and one claiming two
// billion frames, are named as bad input; a frame whose image is not a PNG is a named error.
TEST_F(A3nEvalTest, AManifestOrImageThatIsNotADatasetsIsNamed) {
  const fs::path bad = fs::path(::testing::TempDir()) / "pomona_bad_dataset";
  fs::remove_all(bad);
  fs::copy(*dir_, bad, fs::copy_options::recursive);
  auto manifest = [&](const std::string& text) { std::ofstream(bad / "dataset.json") << text; };
  manifest(R"({"format": "pomona-dataset-1"})");
  try {
    DatasetReader d(bad.string());
    ADD_FAILURE() << "read a manifest without frames";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("dataset.json"), std::string::npos) << e.what();
  }
  manifest(R"({"format": "pomona-dataset-1", "frames": 2000000000})");
  const DatasetReader huge(bad.string());  // what is in the folder is read, not the count
  EXPECT_EQ(huge.Frames(), DatasetReader(*dir_).Frames());
  std::ofstream(bad / "rgb" / "000000.png") << "GIF89a not a png";
  try {
    huge.LoadFrame(0);
    ADD_FAILURE() << "loaded a GIF as a PNG";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is not a PNG file"), std::string::npos) << e.what();
  }
  fs::remove_all(bad);
}

TEST_F(A3nEvalTest, TheOracleScoresPerfectlyAndNoiseShowsInTheRmse) {
  const DatasetReader d(*dir_);
  EvalOptions o;
  OracleDetector oracle(20);  // the dataset labels fruit of 20 visible pixels or more
  OracleGraspEstimator exact(0.0, 0.0, 1);
  const MethodMetrics m = Evaluate(d, d.Frames(), oracle, exact, o);
  EXPECT_GT(m.true_positives, 20);
  EXPECT_EQ(m.false_positives, 0);
  EXPECT_EQ(m.false_negatives, 0);
  EXPECT_DOUBLE_EQ(m.f1, 1.0);
  EXPECT_NEAR(m.iou_mask, 1.0, 1e-12);
  EXPECT_EQ(m.labelled_by_occlusion, m.detected_by_occlusion);  // every bin found in full
  int labelled = 0;
  for (int n : m.labelled_by_occlusion) labelled += n;
  EXPECT_EQ(labelled, m.true_positives);
  EXPECT_GT(m.labelled_by_occlusion[0], 0);
  EXPECT_GT(m.all.fruit, 10);
  EXPECT_NEAR(m.all.centre_cm, 0.0, 1e-6);
  EXPECT_NEAR(m.all.orientation_deg, 0.0, 1e-3);
  ASSERT_EQ(m.robustness.size(), 7u);
  EXPECT_NEAR(m.robustness.at("outliers_40").centre_cm, 0.0, 1e-6);  // the oracle reads labels, not points

  // 1 cm of noise on each centre coordinate: RMSE of the distance = sqrt(3) cm (within 30 % on
  // this sample); 5 deg of tilt: 5 deg.
  OracleGraspEstimator noisy(0.01, 5.0, 7);
  const MethodMetrics n = Evaluate(d, d.Frames(), oracle, noisy, o);
  EXPECT_NEAR(n.all.centre_cm, std::sqrt(3.0), 0.3 * std::sqrt(3.0));
  EXPECT_NEAR(n.all.orientation_deg, 5.0, 1.5);

  // The classical detector finds some fruit, not all, and not only fruit.
  ClassicalDetector classical(40);
  ClassicalGraspEstimator fit;
  const MethodMetrics c = Evaluate(d, d.Frames(), classical, fit, o);
  EXPECT_GT(c.f1, 0.2);
  EXPECT_LT(c.f1, 1.0);
  EXPECT_GT(c.all.centre_cm, 0.0);
  int found = 0, labelled_c = 0;
  for (size_t b = 0; b < 4; ++b) {
    EXPECT_LE(c.detected_by_occlusion[b], c.labelled_by_occlusion[b]);
    found += c.detected_by_occlusion[b], labelled_c += c.labelled_by_occlusion[b];
  }
  EXPECT_EQ(found, c.true_positives);
  EXPECT_EQ(labelled_c, c.true_positives + c.false_negatives);
  EXPECT_EQ(labelled_c, labelled);  // the same fruit, whatever the method
  // The distance bins' robustness rows hold the bins' own fruit: as is, exactly their RMSEs
  // (the classical fit is deterministic); the all-distance row its own sample.
  for (const auto& [bin, levels] : {std::pair{c.at_04, c.robustness_at_04}, std::pair{c.at_08, c.robustness_at_08}}) {
    if (bin.fruit == 0) {
      EXPECT_TRUE(levels.empty());
      continue;
    }
    ASSERT_EQ(levels.size(), 7u);
    EXPECT_EQ(levels.at("none").fruit, bin.fruit);
    EXPECT_DOUBLE_EQ(levels.at("none").centre_cm, bin.centre_cm);
    EXPECT_DOUBLE_EQ(levels.at("none").orientation_deg, bin.orientation_deg);
    EXPECT_NE(levels.at("outliers_40").centre_cm, bin.centre_cm);
  }
  EXPECT_GT(c.at_04.fruit + c.at_08.fruit, 0) << "no fruit in either bin to tell";
  ASSERT_EQ(c.robustness.size(), 7u);
  EXPECT_GE(c.robustness.at("none").fruit, c.at_04.fruit);
  // The distance bins take every fruit in them, however small the all-distance sample.
  EvalOptions one = o;
  one.max_fruit = 1;
  one.robustness_fruit = 1;
  const MethodMetrics c1 = Evaluate(d, d.Frames(), classical, fit, one);
  EXPECT_LE(c1.all.fruit, 1);
  ASSERT_GT(c.at_04.fruit + c.at_08.fruit, 2) << "too few fruit in the bins to tell them from a sample";
  EXPECT_EQ(c1.at_04.fruit, c.at_04.fruit);
  EXPECT_EQ(c1.at_08.fruit, c.at_08.fruit);
  EXPECT_DOUBLE_EQ(c1.at_04.orientation_deg, c.at_04.orientation_deg);
  EXPECT_DOUBLE_EQ(c1.at_08.centre_cm, c.at_08.centre_cm);
  EXPECT_EQ(c1.robustness_at_04.size(), c.robustness_at_04.size());
  // Fruit mostly in view are found more often than fruit mostly hidden.
  const int hidden = c.labelled_by_occlusion[2] + c.labelled_by_occlusion[3];
  ASSERT_GT(c.labelled_by_occlusion[0], 0);
  ASSERT_GT(hidden, 0);
  EXPECT_GT(static_cast<double>(c.detected_by_occlusion[0]) / c.labelled_by_occlusion[0],
            static_cast<double>(c.detected_by_occlusion[2] + c.detected_by_occlusion[3]) / hidden);
}

// The frames kept for pictures: evenly spread, each detection with its match, the estimates; the
// metrics are the same with or without them; the picture tints a true positive's mask green.
// A dataset of every condition in turn (12 frames, two of each): the detection figures by
// condition add up to the totals and make a table.
TEST(A3nEvalConditionsTest, DetectionIsScoredByCondition) {
  const std::string dir = (fs::temp_directory_path() / ("pomona_a3n_eval_each_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  Scenario s = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/quickstart.yaml");
  s.cameras.base.width = s.cameras.wrist.width = 160;
  s.cameras.base.height = s.cameras.wrist.height = 120;
  DatasetOptions o;
  o.frames = 12;
  o.out = dir;
  o.split = {{"test", 1.0}};
  o.conditions = "each";
  WriteDataset(s, o);
  const DatasetReader d(dir);
  ClassicalDetector classical(20);
  OracleGraspEstimator exact(0.0, 0.0, 1);
  EvalOptions eo;
  eo.max_fruit = 10;
  eo.robustness_fruit = 1;
  const MethodMetrics m = Evaluate(d, d.Frames(), classical, exact, eo);
  ASSERT_EQ(m.by_condition.size(), FieldMix().size());
  ConditionMetrics sum;
  for (const auto& [name, c] : m.by_condition) {
    EXPECT_EQ(c.frames, 2) << name;
    sum.true_positives += c.true_positives;
    sum.false_positives += c.false_positives;
    sum.false_negatives += c.false_negatives;
  }
  EXPECT_GT(m.true_positives, 0);
  EXPECT_EQ(sum.true_positives, m.true_positives);
  EXPECT_EQ(sum.false_positives, m.false_positives);
  EXPECT_EQ(sum.false_negatives, m.false_negatives);
  const std::map<std::string, MethodMetrics> methods{{"classical", m}};
  EXPECT_NE(MetricsMarkdown(methods, dir, 12).find("| classical | dusk | 2 |"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(MetricsJson(methods, dir, 12));
  EXPECT_EQ(j["methods"]["classical"]["by_condition"]["backlit"]["frames"], 2);
  fs::remove_all(dir);
}

TEST_F(A3nEvalTest, ExampleFramesAreDrawnWithoutChangingTheMetrics) {
  const DatasetReader d(*dir_);
  OracleDetector oracle(20);
  EvalOptions o;
  OracleGraspEstimator plain(0.01, 5.0, 7), kept(0.01, 5.0, 7);  // noise drawn in call order
  const MethodMetrics without = Evaluate(d, d.Frames(), oracle, plain, o);
  EXPECT_TRUE(without.examples.empty());
  o.examples = 2;
  const MethodMetrics m = Evaluate(d, d.Frames(), oracle, kept, o);
  EXPECT_EQ(m.true_positives, without.true_positives);
  EXPECT_DOUBLE_EQ(m.all.centre_cm, without.all.centre_cm);
  EXPECT_DOUBLE_EQ(m.robustness.at("outliers_40").orientation_deg, without.robustness.at("outliers_40").orientation_deg);
  ASSERT_EQ(m.examples.size(), 2u);
  EXPECT_EQ(m.examples[0].index, d.Frames()[0]);
  EXPECT_EQ(m.examples[1].index, d.Frames()[2]);
  for (const ExampleFrame& ex : m.examples) {
    ASSERT_EQ(ex.match.size(), ex.detections.size());
    EXPECT_EQ(ex.detections.size(), d.Label(ex.index).fruits.size());  // the oracle finds them all
    for (int g : ex.match) EXPECT_GE(g, 0);
    EXPECT_FALSE(ex.grasp.empty());
  }

  const Image<std::uint8_t> picture = DrawExamples(d, m.examples, "oracle");
  EXPECT_EQ(picture.width, 2 * 320);  // two frames side by side under a 22 px caption
  EXPECT_EQ(picture.height, 240 + 22);
  // Without the grasps' lines, every mask pixel inside its box's outline is the frame's tinted
  // green (boxes of overlapping fruit aside); the lines are drawn over the masks.
  std::vector<ExampleFrame> no_lines = m.examples;
  for (ExampleFrame& ex : no_lines) ex.grasp.clear();
  const Image<std::uint8_t> masks_only = DrawExamples(d, no_lines, "oracle");
  EXPECT_NE(masks_only.data, picture.data);
  const RgbdFrame f = d.LoadFrame(m.examples[0].index, false);
  int inside = 0, tinted = 0;
  for (const Detection& det : m.examples[0].detections) {
    for (int p : det.pixels) {
      const int x = p % f.rgb.width, y = p / f.rgb.width;
      if (x <= det.box[0] || y <= det.box[1] || x >= det.box[0] + det.box[2] - 1 || y >= det.box[1] + det.box[3] - 1) continue;
      ++inside;
      bool same = true;
      for (int c = 0; c < 3; ++c) {
        const double want = 0.55 * f.rgb.at(x, y, c) + 0.45 * (c == 1 ? 200 : 60);
        same = same && std::abs(masks_only.at(x, y + 22, c) - want) <= 1.0;
      }
      tinted += same;
    }
  }
  ASSERT_GT(inside, 100);
  EXPECT_GT(tinted, 0.9 * inside);
  EXPECT_TRUE(DrawExamples(d, {}, "oracle").data.empty());
}

TEST_F(A3nEvalTest, GraspSamplesHoldTheFruitAndItsSurroundings) {
  const DatasetReader d(*dir_);
  const std::vector<GraspSample> s = ExtractGraspSamples(d, {0, 1});
  ASSERT_GT(s.size(), 5u);
  for (const GraspSample& g : s) {
    ASSERT_GE(g.fruit_C.size(), 10u);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : g.fruit_C) c += p;
    c /= static_cast<double>(g.fruit_C.size());
    // The visible cap lies in front of the centre, within an apple's radius of it.
    EXPECT_LT((c - g.centre_C).norm(), 0.06);
    EXPECT_LT(c.z(), g.centre_C.z());
    for (const auto& p : g.env_C) EXPECT_LE((p - c).norm(), 0.3 + 1e-9);
  }
}

// A fresh dataset of `frames` quickstart frames of `seed` under `conditions` in the temporary
// folder `name`, for the committed weights' tests (a scenario and seeds they were not trained on).
std::string QuickstartDataset(const std::string& name, std::uint64_t seed, int frames, const std::string& conditions) {
  const std::string dir = (fs::temp_directory_path() / name).string();
  fs::remove_all(dir);
  Scenario s = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/quickstart.yaml");
  s.seed = seed;
  DatasetOptions o;
  o.frames = frames;
  o.out = dir;
  o.conditions = conditions;
  WriteDataset(s, o);
  return dir;
}

// The field weights (assets/models/a3n_rpn_field.pt) find more of the fruit of field-condition
// frames than the default weights, on frames of a scenario and seed neither was trained on
// (quickstart, seed 4243: 12 frames, two of each condition, at 640 x 480).
TEST(A3nCommittedWeightsTest, FieldWeightsFindMoreFruitInFieldFrames) {
  const std::string dir = QuickstartDataset("pomona_a3n_field_ds", 4243, 12, "each");
  const DatasetReader d(dir);
  OracleGraspEstimator exact(0.0, 0.0, 1);
  EvalOptions eo;
  eo.max_fruit = 1;
  eo.robustness_fruit = 1;
  auto f1 = [&](const std::string& model) {
    A3nDetector detector(model, 0.5, 40, PerceptionConfig{}.a3n_refine_px);
    return Evaluate(d, d.Frames(), detector, exact, eo);
  };
  const MethodMetrics nominal = f1(DefaultRpnModel()), field = f1(AssetPath("models/a3n_rpn_field.pt"));
  std::printf("field frames: default weights F1 %.3f, field weights F1 %.3f\n", nominal.f1, field.f1);
  EXPECT_GT(nominal.true_positives + nominal.false_negatives, 60) << "too few fruit in view to tell";
  // On the held-out set of paper_fankhauser the field weights gain 0.13 - 0.27 F1 in each field
  // condition (model card); on these frames at least 0.05 overall (measured 0.56 against 0.89).
  EXPECT_GT(field.f1, nominal.f1 + 0.05);
  fs::remove_all(dir);
}

// The committed weights find the fruit of frames they never saw: another scenario (quickstart)
// and seed than their training data, full 640 x 480 frames.
TEST(A3nCommittedWeightsTest, DetectFruitInRenderedFrames) {
  const std::string dir = QuickstartDataset("pomona_a3n_weights_ds", 4242, 6, "nominal");
  const DatasetReader d(dir);
  A3nDetector detector(DefaultRpnModel(), 0.5, 40, PerceptionConfig{}.a3n_refine_px);
  A3nGraspEstimator estimator(DefaultGraspModel());
  EvalOptions eo;
  eo.max_fruit = 60;
  eo.robustness_fruit = 1;
  const MethodMetrics m = Evaluate(d, d.Frames(), detector, estimator, eo);
  EXPECT_GT(m.true_positives + m.false_negatives, 50) << "too few fruit in view to tell";
  std::printf("committed weights: F1 %.3f (precision %.3f, recall %.3f), mask IoU %.3f, centre RMSE %.2f cm, orientation RMSE %.1f deg\n", m.f1, m.precision, m.recall, m.iou_mask, m.all.centre_cm, m.all.orientation_deg);
  EXPECT_GT(m.f1, 0.8) << "precision " << m.precision << " recall " << m.recall;
  EXPECT_GT(m.iou_mask, 0.7);
  EXPECT_LT(m.all.centre_cm, 3.0);  // the grasp net on the true masks' points

  // The guided filter moves mask edges, not boxes: the same detections as the network's own
  // masks give, with masks closer to the true ones.
  A3nDetector unrefined(DefaultRpnModel(), 0.5, 40, 0);
  eo.max_fruit = 1;
  const MethodMetrics u = Evaluate(d, d.Frames(), unrefined, estimator, eo);
  std::printf("without the refinement: mask IoU %.3f\n", u.iou_mask);
  EXPECT_EQ(u.true_positives, m.true_positives);
  EXPECT_EQ(u.false_positives, m.false_positives);
  EXPECT_GT(m.iou_mask, u.iou_mask + 0.02);

  // Depth trims a mask: the same image with every third pixel of a detection's mask pushed
  // 0.5 m back, and some others without depth, gives the mask without the pushed pixels.
  RgbdFrame f = d.LoadFrame(0);
  const std::vector<Detection> before = detector.Detect(f);
  ASSERT_FALSE(before.empty());
  const Detection& big = *std::max_element(before.begin(), before.end(), [](const Detection& a, const Detection& b) {
    return a.pixels.size() < b.pixels.size();
  });
  std::set<int> pushed, blank, rest;
  for (size_t j = 0; j < big.pixels.size(); ++j) {
    const int p = big.pixels[j];
    if (j % 3 == 0) f.depth.data[static_cast<size_t>(p)] += 0.5f, pushed.insert(p);
    else if (j % 5 == 0) f.depth.data[static_cast<size_t>(p)] = 0.0f, blank.insert(p);
    else rest.insert(p);
  }
  bool found = false;
  for (const Detection& a : detector.Detect(f)) {
    if (a.box != big.box) continue;
    found = true;
    const std::set<int> got(a.pixels.begin(), a.pixels.end());
    for (int p : pushed) EXPECT_EQ(got.count(p), 0u);
    for (int p : blank) EXPECT_EQ(got.count(p), 1u);
    // The rest stay, but for a rim pixel or two that the moved median puts beyond the radius
    // (or within it: a pixel the first mask's median left out may come in).
    size_t kept = 0;
    for (int p : rest) kept += got.count(p);
    EXPECT_GE(kept, 0.98 * rest.size()) << kept << " of " << rest.size();
    EXPECT_LE(got.size(), blank.size() + kept + 0.03 * rest.size());
  }
  EXPECT_TRUE(found) << "the colour image is the same: so is the detection";
  fs::remove_all(dir);
}

// A detection's grasp input: its mask's pixels with depth, back-projected.
GraspInput InputOf(const RgbdFrame& frame, const Detection& d) {
  GraspInput in;
  in.frame = &frame;
  in.detection = &d;
  for (int p : d.pixels) {
    const float z = frame.depth.data[static_cast<size_t>(p)];
    if (z <= 0.0f) continue;
    const CameraIntrinsics& k = frame.intrinsics;
    const double u = p % frame.depth.width, v = p / frame.depth.width;
    in.fruit_W.push_back(frame.X_WC * Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z));
  }
  return in;
}

// `run --jobs J` gives each worker its share of the cores, so perception must not depend on
// libtorch's thread count: the same detections, masks and grasps, to the bit, on one thread and
// on two. The confidences may differ in float's last bit (libtorch splits some of the RPN's
// sums by thread), 1e-6 of a score that is kept from 0.5.
TEST(A3nCommittedWeightsTest, TheAnswersAreTheSameOnOneLibtorchThreadAndOnTwo) {
  const std::string dir = QuickstartDataset("pomona_a3n_threads_ds", 4244, 1, "nominal");
  const RgbdFrame frame = DatasetReader(dir).LoadFrame(0);
  TuneTorchForCpu(0);
  const int before = torch::get_num_threads();
  A3nDetector detector(DefaultRpnModel(), 0.5, 40, PerceptionConfig{}.a3n_refine_px);
  A3nGraspEstimator estimator(DefaultGraspModel());
  struct Answer {
    std::vector<Detection> detections;
    std::vector<GraspEstimate> grasps;
  };
  auto answer = [&](int threads) {
    torch::set_num_threads(threads);
    Answer a;
    a.detections = detector.Detect(frame);
    for (const Detection& d : a.detections) {
      a.grasps.push_back(estimator.Estimate(InputOf(frame, d)));
    }
    return a;
  };
  const Answer one = answer(1), two = answer(2);
  torch::set_num_threads(before);
  ASSERT_GT(one.detections.size(), 5u);
  ASSERT_EQ(one.detections.size(), two.detections.size());
  int grasps = 0;
  for (size_t i = 0; i < one.detections.size(); ++i) {
    EXPECT_EQ(one.detections[i].box, two.detections[i].box);
    EXPECT_NEAR(one.detections[i].score, two.detections[i].score, 1e-6);
    EXPECT_EQ(one.detections[i].pixels, two.detections[i].pixels);
    EXPECT_EQ(one.grasps[i].ok, two.grasps[i].ok);
    grasps += one.grasps[i].ok;
    EXPECT_EQ(one.grasps[i].centre_W, two.grasps[i].centre_W) << "detection " << i;
    EXPECT_EQ(one.grasps[i].approach_W, two.grasps[i].approach_W) << "detection " << i;
  }
  EXPECT_GT(grasps, 5);
  fs::remove_all(dir);
}

// The harvest loop estimates a frame's fruit together, in batches: each as it is alone (the
// batch's matrix products may round differently: within 1e-4 cm and 1e-4 rad), a fruit with too
// few points not estimated and the others unmoved by it, and the same answer every time.
TEST(A3nCommittedWeightsTest, ABatchOfFruitIsEstimatedAsEachAlone) {
  const std::string dir = QuickstartDataset("pomona_a3n_batch_ds", 4245, 1, "nominal");
  const RgbdFrame frame = DatasetReader(dir).LoadFrame(0);
  A3nDetector detector(DefaultRpnModel(), 0.5, 40, PerceptionConfig{}.a3n_refine_px);
  A3nGraspEstimator estimator(DefaultGraspModel());
  const std::vector<Detection> dets = detector.Detect(frame);
  std::vector<GraspInput> inputs;
  for (const Detection& d : dets) inputs.push_back(InputOf(frame, d));
  ASSERT_GT(inputs.size(), 8u);  // more than one batch
  inputs[2].fruit_W.resize(3);  // too few to estimate
  const std::vector<GraspEstimate> batch = estimator.EstimateAll(inputs);
  ASSERT_EQ(batch.size(), inputs.size());
  EXPECT_FALSE(batch[2].ok);
  int ok = 0;
  for (size_t k = 0; k < inputs.size(); ++k) {
    const GraspEstimate alone = estimator.Estimate(inputs[k]);
    ASSERT_EQ(batch[k].ok, alone.ok) << "fruit " << k;
    if (!alone.ok) continue;
    ++ok;
    EXPECT_LT((batch[k].centre_W - alone.centre_W).norm(), 1e-6) << "fruit " << k;
    EXPECT_LT((batch[k].approach_W - alone.approach_W).norm(), 1e-4) << "fruit " << k;
    EXPECT_NEAR(batch[k].radius, alone.radius, 1e-6);
  }
  EXPECT_GT(ok, 5);
  const std::vector<GraspEstimate> again = estimator.EstimateAll(inputs);
  for (size_t k = 0; k < inputs.size(); ++k) EXPECT_EQ(again[k].centre_W, batch[k].centre_W);
  fs::remove_all(dir);
}

// A net that answers a centre 5 m from the points (what the committed one did on a few sparse,
// degraded point sets): the estimator cuts it to kMaxCentreOffset along the same direction.
TEST(A3nGraspEstimatorTest, ACentreFarFromThePointsIsCutToTheLongestBelievableOffset) {
  torch::manual_seed(1);
  GraspNet net(GraspConfig{});
  {
    torch::NoGradGuard g;
    auto params = net->named_parameters();
    params["head.6.weight"].zero_();
    params["head.6.bias"].copy_(torch::tensor({0.f, 0.f, 500.f, 0.f, 0.f, 0.f}));  // cm, view frame
  }
  const std::string path = (fs::temp_directory_path() / "pomona_far_centre_grasp.pt").string();
  SaveGrasp(net, path);
  A3nGraspEstimator estimator(path);
  RgbdFrame frame;
  frame.X_WC = Eigen::Translation3d(0.2, -0.1, 1.0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX());
  GraspInput in;
  in.frame = &frame;
  const Eigen::Vector3d centre_C(0.05, 0.02, 0.5);
  for (int i = 0; i < 400; ++i) {  // the near cap of a 4 cm sphere
    const double a = 0.05 * i, b = 0.7 * std::sqrt((i % 20) / 20.0);
    in.fruit_W.push_back(frame.X_WC * (centre_C + 0.04 * Eigen::Vector3d(std::sin(b) * std::cos(a), std::sin(b) * std::sin(a), -std::cos(b))));
  }
  const GraspEstimate e = estimator.Estimate(in);
  ASSERT_TRUE(e.ok);
  // The centroid the net's input is taken at: of the filtered 5 mm voxels, camera frame.
  Points fruit_C;
  for (const auto& p : in.fruit_W) fruit_C.push_back(frame.X_WC.inverse() * p);
  const Points voxels = FruitVoxels(fruit_C);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : voxels) centroid += p / static_cast<double>(voxels.size());
  centroid = frame.X_WC * centroid;
  const Eigen::Vector3d offset = e.centre_W - centroid;
  EXPECT_NEAR(offset.norm(), kMaxCentreOffset, 1e-6);
  // Along the view frame's z: away from the camera, through the centroid.
  EXPECT_GT(offset.normalized().dot((centroid - frame.X_WC.translation()).normalized()), 0.999);
  fs::remove(path);
}

// The estimator's obstacles are the wood's surface pixels: a flying pixel off the branch's edge
// (wood in the labels, at a depth between it and the wall behind) is left out, as the harvest
// loop leaves it out; fruit, leaves and the robot are sorted as labelled.
TEST(A3nSplitPixelsTest, ObstaclesAreTheWoodsSurfacePixels) {
  RgbdFrame f;
  f.intrinsics = CameraIntrinsics::FromHorizontalFov(12, 6, 1.2);
  f.rgb = Image<std::uint8_t>(12, 6, 3);
  f.depth = Image<float>(12, 6, 1, 3.0f);
  f.instances = Image<std::uint16_t>(12, 6, 1, instance::kLeaf);
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 4; ++x) {
      f.instances.at(x, y) = instance::kWood;  // a branch 1 m away, 4 px wide
      f.depth.at(x, y) = 1.0f;
    }
  }
  f.instances.at(4, 2) = instance::kWood;  // its flying pixel
  f.depth.at(4, 2) = 2.0f;
  f.instances.at(8, 1) = 7;  // fruit 7
  f.instances.at(8, 2) = 7;
  f.instances.at(11, 5) = instance::kRobot;
  const LabelledPixels p = SplitPixels(f);
  EXPECT_EQ(p.obstacles.size(), 24u);
  EXPECT_EQ(std::count(p.obstacles.begin(), p.obstacles.end(), 2 * 12 + 4), 0);
  ASSERT_EQ(p.fruit.size(), 1u);
  EXPECT_EQ(p.fruit.at(7), (std::vector<int>{1 * 12 + 8, 2 * 12 + 8}));
  EXPECT_EQ(p.foliage.size(), 72u - 25u - 2u - 1u);
}

TEST(A3nDegradeTest, RemovesAndReplacesTheAskedFractions) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 2000; ++i) pts.emplace_back(0.001 * (i % 40), 0.001 * (i / 40), 0.5);
  Rng rng(3);
  EXPECT_NEAR(Degrade(pts, 0.4, 0.0, rng).size(), 1200.0, 80.0);
  const auto out = Degrade(pts, 0.0, 0.2, rng);
  ASSERT_EQ(out.size(), pts.size());
  int moved = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    if ((out[i] - pts[i]).norm() > 1e-12) ++moved;
    EXPECT_GE(out[i].z(), 0.47 - 1e-12);
    EXPECT_LE(out[i].z(), 0.53 + 1e-12);
  }
  EXPECT_NEAR(moved, 400, 60);
  // WithScatteredPoints keeps the points and adds that many inside the same grown box.
  const auto more = WithScatteredPoints(pts, 300, rng);
  ASSERT_EQ(more.size(), pts.size() + 300);
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(more[i], pts[i]);
  for (size_t i = pts.size(); i < more.size(); ++i) {
    EXPECT_GE(more[i].x(), -0.03 - 1e-12);
    EXPECT_LE(more[i].x(), 0.039 + 0.03 + 1e-12);
    EXPECT_GE(more[i].z(), 0.47 - 1e-12);
    EXPECT_LE(more[i].z(), 0.53 + 1e-12);
  }
  EXPECT_TRUE(WithScatteredPoints({}, 5, rng).empty());
}

}  // namespace
}  // namespace pomona::a3n
