#include "perception/detector.h"

#include <gtest/gtest.h>

#include <set>

#include "sim/camera_rig.h"
#include "sim/d435_noise.h"
#include "sim/orchard_generator.h"
#include "sim/renderer.h"

namespace pomona {
namespace {

double IoU(const std::vector<int>& a, const std::vector<int>& b) {
  const std::set<int> sa(a.begin(), a.end());
  int inter = 0;
  for (int i : b) inter += sa.count(i);
  return static_cast<double>(inter) / (a.size() + b.size() - inter);
}

// Of the wood pixels with depth, the share among `obstacles`.
double WoodSeen(const RgbdFrame& frame, const std::vector<int>& obstacles) {
  const std::set<int> set(obstacles.begin(), obstacles.end());
  int wood = 0, seen = 0;
  for (size_t i = 0; i < frame.instances.data.size(); ++i) {
    if (frame.instances.data[i] != instance::kWood || !(frame.depth.data[i] > 0.0f)) continue;
    ++wood;
    seen += set.count(static_cast<int>(i));
  }
  return static_cast<double>(seen) / wood;
}

// The base camera's view of the quickstart tree (no robot in it).
class DetectorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Scenario s = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/quickstart.yaml");
    orchard_ = new Orchard(GenerateOrchard(s.orchard, s.seed));
    Renderer renderer;
    renderer.SetScene(*orchard_);
    renderer.SetLighting(MakeLighting(s.render));
    frame_ = new RgbdFrame(renderer.Render(IntrinsicsOf(s.cameras.base), BaseCameraPose(s), "base"));
  }
  static void TearDownTestSuite() {
    delete frame_;
    delete orchard_;
  }
  static Orchard* orchard_;
  static RgbdFrame* frame_;
};
Orchard* DetectorTest::orchard_ = nullptr;
RgbdFrame* DetectorTest::frame_ = nullptr;

TEST_F(DetectorTest, OracleMasksAreTheInstancePixels) {
  const std::vector<Detection> d = OracleDetector(40).Detect(*frame_);
  ASSERT_GE(d.size(), 5u);
  for (const Detection& x : d) {
    EXPECT_GE(x.pixels.size(), 40u);
    for (int i : x.pixels) ASSERT_EQ(frame_->instances.data[i], x.label);
    EXPECT_DOUBLE_EQ(x.score, 1.0);
  }
  for (int i : OracleDetector(40).ObstaclePixels(*frame_, d, true)) {
    const std::uint16_t id = frame_->instances.data[i];
    ASSERT_TRUE(id == instance::kWood || id == instance::kTrellis || id == instance::kGround) << id;
  }
}

TEST_F(DetectorTest, ClassicalFindsTheRedAndBicolourFruitFromColourAndDepth) {
  const std::vector<Detection> truth = OracleDetector(40).Detect(*frame_);
  const std::vector<Detection> found = ClassicalDetector(40).Detect(*frame_);
  int red_truth = 0, matched = 0, true_positives = 0;
  double iou_sum = 0.0;
  for (const Detection& t : truth) {
    const bool green = orchard_->fruits[t.label - 1].colour_class == FruitColour::kGreen;
    double best = 0.0;
    for (const Detection& f : found) best = std::max(best, IoU(t.pixels, f.pixels));
    if (!green) {
      ++red_truth;
      matched += best >= 0.5;
      if (best >= 0.5) iou_sum += best;
    }
  }
  for (const Detection& f : found) {
    double best = 0.0;
    for (const Detection& t : truth) best = std::max(best, IoU(t.pixels, f.pixels));
    true_positives += best >= 0.5;
  }
  const double recall = static_cast<double>(matched) / red_truth;
  const double precision = static_cast<double>(true_positives) / found.size();
  std::printf("classical: %zu found, recall %.2f of %d red/bicolour, precision %.2f, mean IoU %.2f\n",
              found.size(), recall, red_truth, precision, matched ? iou_sum / matched : 0.0);
  // Measured 0.92, 0.79 and 0.84 (its misses are apples split in two by a leaf or a blush).
  EXPECT_GE(recall, 0.8);
  EXPECT_GE(precision, 0.7);
  EXPECT_GE(iou_sum / matched, 0.75);
}

TEST_F(DetectorTest, ClassicalObstaclesAreMostlyWoodAndGround) {
  const ClassicalDetector dut(40);
  const std::vector<int> obstacles = dut.ObstaclePixels(*frame_, dut.Detect(*frame_), true);
  int solid = 0;
  for (int i : obstacles) {
    const std::uint16_t id = frame_->instances.data[i];
    solid += id == instance::kWood || id == instance::kTrellis || id == instance::kGround;
  }
  const double wood_seen = WoodSeen(*frame_, obstacles);
  std::printf("classical obstacles: %zu px, %.2f wood/trellis/ground; %.2f of the wood\n", obstacles.size(),
              static_cast<double>(solid) / obstacles.size(), wood_seen);
  // Measured 0.90 and 1.00: the rest are green apples, which look like foliage to colour.
  EXPECT_GE(static_cast<double>(solid) / obstacles.size(), 0.85);
  EXPECT_GE(wood_seen, 0.95);
}

// The D435's lateral jitter and flying pixels give some sky pixels the depth of the leaf or
// twig beside them; seen as obstacles they drew the foliage the map should leave out.
TEST_F(DetectorTest, ClassicalObstaclesLeaveOutTheSkyPixelsThatDepthNoiseGaveADepth) {
  const Scenario s = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/quickstart.yaml");
  RgbdFrame noisy = *frame_;
  Rng rng(7, "noise");
  noisy.depth = ApplyD435Noise(*frame_, s.sensor, rng);
  int sky_with_depth = 0;
  for (size_t i = 0; i < noisy.depth.data.size(); ++i) {
    sky_with_depth += noisy.instances.data[i] == instance::kSky && noisy.depth.data[i] > 0.0f;
  }
  const ClassicalDetector dut(40);
  const std::vector<int> obstacles = dut.ObstaclePixels(noisy, dut.Detect(noisy), true);
  int sky = 0;
  for (int i : obstacles) sky += noisy.instances.data[static_cast<size_t>(i)] == instance::kSky;
  const double wood_seen = WoodSeen(noisy, obstacles);
  std::printf("noisy frame: %d sky pixels with depth, %d of them obstacles; %.2f of the wood\n", sky_with_depth, sky,
              wood_seen);
  EXPECT_GT(sky_with_depth, 100) << "the noise should spread edges onto the sky";
  EXPECT_EQ(sky, 0);
  EXPECT_GE(wood_seen, 0.95);
}

}  // namespace
}  // namespace pomona
