#include "sim/renderer.h"

#include <gtest/gtest.h>

#include "sim/camera_rig.h"
#include "sim/labels.h"
#include "sim/orchard_generator.h"

namespace pomona {
namespace {

using Eigen::Vector3d;

// One red fruit at (0, 0, 1) hanging from a branch above it, nothing else.
Orchard OneFruit() {
  Orchard o;
  o.trees.push_back({0, Vector3d(0.6, 0.2, 0), 2.0});
  o.branches.push_back({Vector3d(-0.4, 0.0, 1.1), Vector3d(0.4, 0.0, 1.1), 0.01, 0.01, 0});
  Fruit f;
  f.id = 1;
  f.centre = Vector3d(0, 0, 1);
  f.radius = 0.04;
  f.mass = 0.2;
  f.stem_anchor = Vector3d(0, 0, 1.09);
  f.stem_length = 0.05;
  f.colour = Eigen::Vector3f(0.6f, 0.06f, 0.05f);
  o.fruits.push_back(f);
  return o;
}

class RendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { renderer_ = new Renderer; }
  static void TearDownTestSuite() { delete renderer_; }
  static Renderer* renderer_;
  CameraIntrinsics k_ = CameraIntrinsics::FromHorizontalFov(320, 240, 69.0 * M_PI / 180.0);
  Eigen::Isometry3d X_WC_ = LookAt(Vector3d(0, -0.5, 1.0), Vector3d(0, 0, 1.0));
};
Renderer* RendererTest::renderer_ = nullptr;

TEST_F(RendererTest, DepthIdsAndColourAgreeWithTheGeometry) {
  const Orchard o = OneFruit();
  renderer_->SetScene(o);
  renderer_->SetLighting(Lighting{});
  const RgbdFrame dut = renderer_->Render(k_, X_WC_, "test");
  ASSERT_EQ(dut.depth.width, 320);
  ASSERT_EQ(dut.instances.height, 240);
  // The image centre sees the fruit's front, 0.5 - r away.
  const int cx = 160, cy = 120;
  EXPECT_EQ(dut.instances.at(cx, cy), 1);
  EXPECT_NEAR(dut.depth.at(cx, cy), 0.46, 0.002);
  // Every fruit pixel back-projects onto the sphere (tessellation error < 2 mm); the fruit is red.
  int fruit_pixels = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      const std::uint16_t id = dut.instances.at(x, y);
      const float z = dut.depth.at(x, y);
      if (id == 1) {
        ++fruit_pixels;
        const Vector3d p_W = dut.X_WC * k_.Backproject(x, y, z);
        ASSERT_NEAR((p_W - o.fruits[0].centre).norm(), 0.04, 0.002) << x << "," << y;
        EXPECT_GT(dut.rgb.at(x, y, 0), dut.rgb.at(x, y, 1));
      } else if (id == instance::kSky) {
        ASSERT_EQ(z, 0.0f);
      }
    }
  }
  // The projected disc: pi (f r / sqrt(d^2 - r^2))^2 pixels.
  const double rad_px = k_.fx * 0.04 / std::sqrt(0.25 - 0.0016);
  EXPECT_NEAR(fruit_pixels, M_PI * rad_px * rad_px, 0.05 * M_PI * rad_px * rad_px);
  // The branch above shows as wood, the ground below as ground.
  EXPECT_EQ(dut.instances.at(cx, 120 - static_cast<int>(k_.fy * 0.1 / 0.5)), instance::kWood);
  EXPECT_EQ(renderer_->Render(k_, X_WC_).rgb.data, dut.rgb.data);  // deterministic
}

TEST_F(RendererTest, FruitPosesMoveAndHideFruit) {
  const Orchard o = OneFruit();
  renderer_->SetScene(o);
  Eigen::Isometry3d moved = Eigen::Isometry3d::Identity();
  moved.translation() = Vector3d(0.1, 0, 1);
  renderer_->SetFruitPoses({moved});
  const RgbdFrame dut = renderer_->Render(k_, X_WC_);
  double sum_x = 0;
  int n = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      if (dut.instances.at(x, y) == 1) sum_x += x, ++n;
    }
  }
  ASSERT_GT(n, 100);
  EXPECT_NEAR(sum_x / n, k_.cx + k_.fx * 0.1 / 0.5, 2.0);
  renderer_->SetFruitPoses({moved}, {true});
  for (std::uint16_t id : renderer_->Render(k_, X_WC_).instances.data) ASSERT_NE(id, 1);
  EXPECT_THROW(renderer_->SetFruitPoses({}), std::invalid_argument);
}

TEST_F(RendererTest, LabelsOfAnUnoccludedFruit) {
  const Orchard o = OneFruit();
  renderer_->SetScene(o);
  const RgbdFrame frame = renderer_->Render(k_, X_WC_);
  const std::vector<FruitLabel> dut = LabelFrame(frame, o);
  ASSERT_EQ(dut.size(), 1u);
  const FruitLabel& l = dut[0];
  EXPECT_EQ(l.id, 1);
  EXPECT_GT(l.visible_fraction, 0.95);
  EXPECT_NEAR(l.distance_m, 0.5, 1e-9);
  EXPECT_NEAR(l.centre_C.z(), 0.5, 1e-9);
  // Amodal box around the projected disc.
  const double rad_px = k_.fx * 0.04 / std::sqrt(0.25 - 0.0016);
  EXPECT_NEAR(l.bbox[2], 2 * rad_px, 2.0);
  EXPECT_NEAR(l.bbox[0], k_.cx - rad_px, 1.5);
  // Nothing in the way: the approach is the line of sight, straight along the optical axis.
  EXPECT_NEAR(l.grasp.approach_C.z(), 1.0, 1e-9);
  EXPECT_NEAR(l.grasp.euler[0], 0.0, 1e-9);
  EXPECT_NEAR(l.grasp.euler[1], 0.0, 1e-9);
  EXPECT_GT(l.grasp.clearance_m, 0.0);
}

TEST_F(RendererTest, LeavesOccludeAndBranchesDeflectTheGrasp) {
  Orchard o = OneFruit();
  // A leaf hiding the left half of the fruit, and a branch across the line of sight.
  Leaf leaf;
  leaf.X_WL.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // normal towards the camera
  leaf.X_WL.translation() = Vector3d(-0.03, -0.1, 1.0);
  leaf.length = 0.06;
  leaf.width = 0.1;
  leaf.thickness = 0.001;
  leaf.colour = Eigen::Vector3f(0.2f, 0.4f, 0.1f);
  o.leaves.push_back(leaf);
  o.branches.push_back({Vector3d(-0.5, -0.15, 1.0), Vector3d(0.5, -0.15, 1.0), 0.01, 0.01, 0});
  renderer_->SetScene(o);
  const RgbdFrame frame = renderer_->Render(k_, X_WC_);
  const std::vector<FruitLabel> dut = LabelFrame(frame, o);
  ASSERT_EQ(dut.size(), 1u);
  EXPECT_LT(dut[0].visible_fraction, 0.8);
  EXPECT_GT(dut[0].visible_fraction, 0.2);
  // The branch blocks the straight approach: the chosen one tilts up or down, away from it.
  const GraspLabel& g = dut[0].grasp;
  EXPECT_GT(std::abs(g.approach_W.z()), 0.2);
  EXPECT_LT(std::acos(g.approach_W.dot(Vector3d::UnitY())), M_PI / 4 + 1e-9);
  EXPECT_GT(g.clearance_m, 0.0);
}

TEST_F(RendererTest, RendersTheGeneratedOrchardFromTheBaseCamera) {
  const Scenario s = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/quickstart.yaml");
  const Orchard o = GenerateOrchard(s.orchard, s.seed);
  renderer_->SetScene(o);
  renderer_->SetLighting(MakeLighting(s.render));
  const RgbdFrame dut = renderer_->Render(IntrinsicsOf(s.cameras.base), BaseCameraPose(s), "base");
  std::map<std::uint16_t, int> classes;
  for (std::uint16_t id : dut.instances.data) ++classes[id >= 1 && id <= instance::kMaxFruit ? 1 : id];
  EXPECT_GT(classes[1], 1000);               // fruit
  EXPECT_GT(classes[instance::kLeaf], 1000);
  EXPECT_GT(classes[instance::kWood], 100);
  EXPECT_GT(classes[instance::kGround], 100);
  EXPECT_GT(classes[instance::kSky], 100);
  EXPECT_GT(LabelFrame(dut, o).size(), 3u);
}

}  // namespace
}  // namespace pomona
