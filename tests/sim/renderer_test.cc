#include "sim/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>
#include <map>
#include <set>
#include <utility>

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
  // `o` from the default view under the default light, without and with the field scene.
  std::pair<RgbdFrame, RgbdFrame> PlainAndField(const Orchard& o) {
    renderer_->SetScene(o);
    Lighting l;
    renderer_->SetLighting(l);
    RgbdFrame plain = renderer_->Render(k_, X_WC_);
    l.field_scene = true;
    renderer_->SetLighting(l);
    return {std::move(plain), renderer_->Render(k_, X_WC_)};
  }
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

// Mean of one channel-weighted luminance over the pixels whose id passes `keep`.
template <class Keep>
double MeanLinear(const Image<float>& light, const RgbdFrame& f, Keep keep) {
  double sum = 0.0;
  int n = 0;
  for (int p = 0; p < light.width * light.height; ++p) {
    if (!keep(f.instances.data[static_cast<size_t>(p)])) continue;
    const float* c = &light.data[static_cast<size_t>(p) * 3];
    sum += 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

TEST_F(RendererTest, OvercastSkyIsThreeTimesBrighterAtTheZenithThanAtTheHorizon) {
  renderer_->SetScene(OneFruit());
  Lighting l;
  l.sky = SkyModel::kOvercast;
  l.sky_luminance = 0.8;
  l.sky_colour = Eigen::Vector3f::Ones();
  renderer_->SetLighting(l);
  const Vector3d eye(0, -5, 1.5);
  Image<float> up, level;
  const RgbdFrame f_up = renderer_->Render(k_, LookAt(eye, eye + Vector3d(0.01, 0, 1)), "up", &up);
  renderer_->Render(k_, LookAt(eye, eye + Vector3d(0, -1, 0)), "level", &level);
  EXPECT_TRUE(f_up.rgb.empty());  // the linear light instead
  // CIE overcast sky (type 1): L(zenith) / L(horizon) = 1 + 4 exp(-0.7) = 2.99; the image centre
  // is the zenith (to 0.6 deg) and the horizon; within 2 %.
  const auto centre = [&](const Image<float>& im) { return im.at(160, 120, 1); };
  EXPECT_NEAR(centre(up), 0.8, 0.8 * 0.02);
  EXPECT_NEAR(centre(up) / centre(level), 2.986, 0.06);
}

TEST_F(RendererTest, ClearSkyIsBrightestTowardsTheSun) {
  renderer_->SetScene(OneFruit());
  Lighting l;
  l.sky = SkyModel::kClear;
  l.sun_direction = Vector3d(0, -1, -1);  // the sun 45 deg up in +y
  renderer_->SetLighting(l);
  const Vector3d eye(0, -5, 1.5);
  Image<float> to_sun, away;
  renderer_->Render(k_, LookAt(eye, eye + Vector3d(0, 1, 1)), "sun", &to_sun);
  renderer_->Render(k_, LookAt(eye, eye + Vector3d(0, -1, 1)), "away", &away);
  // The sun's disc at the centre, the circumsolar glow round it (CIE type 12: 10 deg from the
  // sun over 5 times the sky 90 deg from it).
  EXPECT_GT(to_sun.at(160, 120, 1), 20.0f);
  const int off = static_cast<int>(k_.fx * std::tan(10.0 * M_PI / 180.0));
  EXPECT_GT(to_sun.at(160 + off, 120, 1), 5.0f * away.at(160, 120, 1));
}

TEST_F(RendererTest, FieldApplesStayInsideTheirCollider) {
  const Orchard o = OneFruit();
  const auto [sphere, shaped] = PlainAndField(o);
  int n_sphere = 0, n_shaped = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      n_sphere += sphere.instances.at(x, y) == 1;
      if (shaped.instances.at(x, y) != 1) continue;
      ++n_shaped;
      // Inside the collider sphere (2 mm tessellation).
      const Vector3d p_W = shaped.X_WC * k_.Backproject(x, y, shaped.depth.at(x, y));
      ASSERT_LT((p_W - o.fruits[0].centre).norm(), 0.042) << x << "," << y;
    }
  }
  // Height over width 0.8 - 1.05 and the dimples: 75 - 100 % of the sphere's outline.
  EXPECT_LT(n_shaped, n_sphere);
  EXPECT_GT(n_shaped, 0.75 * n_sphere);
}

TEST_F(RendererTest, FieldLeavesHaveASerratedMarginAPaleMidribAndTrellisMaterials) {
  // One large leaf face-on 0.2 m from the camera (about 2 px a millimetre), nothing behind it.
  Orchard o;
  Leaf leaf;
  leaf.X_WL.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  leaf.X_WL.translation() = Vector3d(0, -0.3, 1.0);
  leaf.length = 0.1;
  leaf.width = 0.05;
  leaf.colour = Eigen::Vector3f(0.17f, 0.4f, 0.11f);
  o.leaves.push_back(leaf);
  const auto [plain, field] = PlainAndField(o);
  int n_plain = 0, n_field = 0, n_rib = 0, n_blade = 0;
  double rib = 0, blade = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      n_plain += plain.instances.at(x, y) == instance::kLeaf;
      if (field.instances.at(x, y) != instance::kLeaf) continue;
      ASSERT_EQ(plain.instances.at(x, y), instance::kLeaf) << "only cut from the outline";
      ++n_field;
      const Vector3d p_L = leaf.X_WL.inverse() * (field.X_WC * k_.Backproject(x, y, field.depth.at(x, y)));
      const double u = p_L.x() / (0.5 * leaf.length), v = std::abs(p_L.y()) / (0.5 * leaf.width);
      if (std::abs(u) > 0.6) continue;
      const double g = field.rgb.at(x, y, 1);
      if (v < 0.03) rib += g, ++n_rib;  // 0.75 mm of the centre line; the rib is 1.5 - 2 mm wide
      if (v > 0.3 && v < 0.6) blade += g, ++n_blade;
    }
  }
  // Teeth 9 % of the half-width deep cut 2 - 8 % of the blade (measured 6.3 %); the midrib is
  // brighter in green than the blade between the veins and the margin.
  EXPECT_LT(n_field, 0.98 * n_plain);
  EXPECT_GT(n_field, 0.92 * n_plain);
  ASSERT_GT(n_rib, 20);
  ASSERT_GT(n_blade, 100);
  EXPECT_GT(rib / n_rib, 1.12 * blade / n_blade);  // measured 1.23

  // A post and a wire side by side: the galvanised wire shows a highlight brighter than any
  // of the timber's pixels under the same sun, the timber varies along its grain.
  Orchard t;
  t.posts.push_back({Vector3d(-0.03, 0.0, 0.8), Vector3d(-0.03, 0.0, 1.2), 0.03, 0.03, -1});
  t.wires.push_back({Vector3d(0.05, 0.0, 0.8), Vector3d(0.05, 0.0, 1.2), 0.004, 0.004, -1});
  renderer_->SetScene(t);
  Lighting l;
  l.field_scene = true;
  l.sun_direction = Vector3d(0.0, 1.0, -0.3);  // from behind the camera
  renderer_->SetLighting(l);
  const RgbdFrame posts = renderer_->Render(k_, LookAt(Vector3d(0, -0.3, 1.0), Vector3d(0, 0, 1.0)));
  int wire_max = 0, post_min = 255, post_max = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      if (posts.instances.at(x, y) != instance::kTrellis) continue;
      const int g = posts.rgb.at(x, y, 1);
      const Vector3d p_W = posts.X_WC * k_.Backproject(x, y, posts.depth.at(x, y));
      if (p_W.x() > 0.02) wire_max = std::max(wire_max, g);
      else post_min = std::min(post_min, g), post_max = std::max(post_max, g);
    }
  }
  EXPECT_GT(wire_max, post_max);
  EXPECT_GT(post_max - post_min, 20);
}

class FieldSceneTest : public RendererTest {
 protected:
  void SetUp() override {
    scenario_ = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/paper_fankhauser.yaml");
    orchard_ = GenerateOrchard(scenario_.orchard, scenario_.seed);
    renderer_->SetScene(orchard_);
    k_ = IntrinsicsOf(scenario_.cameras.base);
    k_.width /= 2, k_.height /= 2, k_.fx /= 2, k_.fy /= 2, k_.cx /= 2, k_.cy /= 2;
  }
  Lighting Light(const std::string& preset, bool field) {
    RenderConfig r = scenario_.render;
    r.preset = preset;
    r.field_scene = field;
    return MakeLighting(r);
  }
  Scenario scenario_;
  Orchard orchard_;
};

TEST_F(FieldSceneTest, NeighbouringRowsFillTheBackgroundAndHideNoFruit) {
  const Eigen::Isometry3d X_WC = BaseCameraPose(scenario_);
  renderer_->SetLighting(Light("front_lit", false));
  const RgbdFrame alone = renderer_->Render(k_, X_WC);
  renderer_->SetBackdrop(BuildBackdrop(scenario_, orchard_, 5));
  renderer_->SetLighting(Light("front_lit", true));
  const RgbdFrame field = renderer_->Render(k_, X_WC);
  std::map<std::uint16_t, int> a, b;
  std::set<std::uint16_t> fruit_a, fruit_b;
  for (size_t p = 0; p < alone.instances.data.size(); ++p) {
    const std::uint16_t ia = alone.instances.data[p], ib = field.instances.data[p];
    ++a[ia], ++b[ib];
    if (ia >= 1 && ia <= instance::kMaxFruit) fruit_a.insert(ia);
    if (ib >= 1 && ib <= instance::kMaxFruit) fruit_b.insert(ib);
  }
  const double n = static_cast<double>(alone.instances.data.size());
  // Behind the row, the next one: the sky falls to under a third of what it was, and at least a
  // tenth of the frame is the backdrop.
  EXPECT_GT(a[instance::kSky] / n, 0.1);
  EXPECT_LT(b[instance::kSky], a[instance::kSky] / 3);
  EXPECT_GT(b[instance::kBackdrop] / n, 0.1);
  EXPECT_EQ(a[instance::kBackdrop], 0);
  // The section in front is what it was, but for the apples' shapes: they show 75 - 100 % of
  // their spheres' pixels (so a fruit seen by a few pixels may vanish), and the leaves: a little
  // more of them behind the apples, less at their serrated margins (measured -2.7 % in all).
  std::vector<std::uint16_t> kept;
  std::set_intersection(fruit_a.begin(), fruit_a.end(), fruit_b.begin(), fruit_b.end(), std::back_inserter(kept));
  EXPECT_EQ(kept.size(), fruit_b.size());
  EXPECT_GE(kept.size(), 0.95 * fruit_a.size());
  EXPECT_GT(b[instance::kLeaf], 0.94 * a[instance::kLeaf]);
  EXPECT_LT(b[instance::kLeaf], 1.04 * a[instance::kLeaf]);
}

TEST_F(FieldSceneTest, TheCanopiesShadeTheSkyLightInside) {
  renderer_->SetBackdrop(BuildBackdrop(scenario_, orchard_, 5));
  Lighting l = Light("overcast", true);
  l.sun_intensity = 0.0;  // the sky's light alone
  const Eigen::Isometry3d X_WC = BaseCameraPose(scenario_);
  const auto leaf_light = [&](bool occlusion) {
    l.ambient_occlusion = occlusion;
    renderer_->SetLighting(l);
    Image<float> light;
    const RgbdFrame f = renderer_->Render(k_, X_WC, "base", &light);
    return MeanLinear(light, f, [](std::uint16_t id) { return id == instance::kLeaf; });
  };
  const double open = leaf_light(false), shaded = leaf_light(true);
  // paper_fankhauser's canopy (leaf area density about 1 m^2/m^3, G = 0.5): the leaves the base
  // camera sees get 10 - 60 % less sky light than under an open sky.
  EXPECT_LT(shaded, 0.9 * open);
  EXPECT_GT(shaded, 0.4 * open);
}

TEST_F(FieldSceneTest, GroundCoversDiffer) {
  RenderConfig r = scenario_.render;
  r.preset = "overcast";
  r.field_scene = true;
  const Eigen::Isometry3d X_WC = LookAt(Vector3d(0, -1.2, 1.2), Vector3d(0, -1.0, 0.0));
  std::map<std::string, double> mean;
  for (const char* g : {"grass", "soil", "mulch", "mown"}) {
    r.ground = g;
    renderer_->SetLighting(MakeLighting(r));
    Image<float> light;
    const RgbdFrame f = renderer_->Render(k_, X_WC, "base", &light);
    mean[g] = MeanLinear(light, f, [](std::uint16_t id) { return id == instance::kGround; });
  }
  // Reflective mulch over twice as bright as soil or grass; mown strips between soil and grass
  // or brighter (mower stripes).
  EXPECT_GT(mean["mulch"], 2.0 * mean["soil"]);
  EXPECT_GT(mean["mulch"], 2.0 * mean["grass"]);
  EXPECT_NE(mean["soil"], mean["grass"]);
  EXPECT_GT(mean["mown"], 0.0);
}

TEST_F(FieldSceneTest, TheColourSensorExposesTheLinearLightSeeded) {
  ColourSensorConfig c;
  c.enabled = true;
  renderer_->SetLighting(Light("backlit", false));
  const Eigen::Isometry3d X_WC = BaseCameraPose(scenario_);
  renderer_->SetColourSensor(c, 1);
  const RgbdFrame a = renderer_->Render(k_, X_WC);
  renderer_->SetColourSensor(c, 1);
  const RgbdFrame b = renderer_->Render(k_, X_WC);
  const RgbdFrame next = renderer_->Render(k_, X_WC);  // the sensor's next noise stream
  ASSERT_EQ(a.rgb.data.size(), static_cast<size_t>(k_.width * k_.height * 3));
  EXPECT_EQ(a.rgb.data, b.rgb.data);
  EXPECT_NE(a.rgb.data, next.rgb.data);
  c.enabled = false;
  renderer_->SetColourSensor(c, 1);
  renderer_->SetLighting(Light("nominal", false));
  const RgbdFrame plain = renderer_->Render(k_, X_WC);
  renderer_->SetColourSensor(c, 2);
  EXPECT_EQ(renderer_->Render(k_, X_WC).rgb.data, plain.rgb.data);  // off: no noise, no seed
}

}  // namespace
}  // namespace pomona
