#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "sim/renderer.h"

namespace pomona {
namespace {

double ElevationDeg(const Lighting& l) { return std::asin(-l.sun_direction.normalized().z()) * 180.0 / M_PI; }

TEST(LightingTest, NominalIsTheScenarioKeys) {
  RenderConfig c;
  c.sun_elevation_deg = 30.0;
  c.sun_intensity = 0.7;
  const Lighting l = MakeLighting(c);
  EXPECT_NEAR(ElevationDeg(l), 30.0, 1e-9);
  EXPECT_EQ(l.sun_intensity, 0.7);
  EXPECT_EQ(l.sky, SkyModel::kFlat);
  EXPECT_FALSE(l.field_scene);
  c.preset = "sunset";
  EXPECT_THROW(MakeLighting(c), std::invalid_argument);
}

// Each condition's draws fall in its ranges, spread over them (2000 draws, seed 11), and without
// randomisation it is the ranges' middle.
TEST(LightingTest, FieldConditionsDrawWithinTheirRanges) {
  struct Case {
    const char* preset;
    double elevation_lo, elevation_hi, sun_hi, ambient_lo, ambient_hi;
    SkyModel sky;
  };
  for (const Case& k : {Case{"front_lit", 30, 65, 1.2, 0.2, 0.35, SkyModel::kClear},
                        Case{"backlit", 12, 45, 1.2, 0.2, 0.35, SkyModel::kClear},
                        Case{"overcast", 30, 70, 0.12, 0.45, 0.8, SkyModel::kOvercast},
                        Case{"low_sun", 5, 14, 0.9, 0.12, 0.25, SkyModel::kClear},
                        Case{"dusk", 5, 6, 0.0, 0.0002, 0.002, SkyModel::kOvercast}}) {
    RenderConfig c;
    c.preset = k.preset;
    c.randomise = true;
    c.exposure_jitter = 0.0;
    Rng rng(11);
    double lo = 90.0, hi = 0.0, ambient_sum = 0.0;
    for (int i = 0; i < 2000; ++i) {
      const Lighting l = MakeLighting(c, &rng);
      const double e = ElevationDeg(l);
      lo = std::min(lo, e), hi = std::max(hi, e);
      ASSERT_LE(l.sun_intensity, k.sun_hi + 1e-12) << k.preset;
      ASSERT_GE(l.ambient, k.ambient_lo) << k.preset;
      ASSERT_LE(l.ambient, k.ambient_hi) << k.preset;
      ASSERT_EQ(l.sky, k.sky) << k.preset;
      ambient_sum += l.ambient;
    }
    const double span = k.elevation_hi - k.elevation_lo;
    EXPECT_GE(lo, k.elevation_lo - 1e-9) << k.preset;
    EXPECT_LE(hi, k.elevation_hi + 1e-9) << k.preset;
    EXPECT_LT(lo, k.elevation_lo + 0.02 * span) << k.preset;  // the whole range is used
    EXPECT_GT(hi, k.elevation_hi - 0.02 * span) << k.preset;
    // Uniform: the mean within 3 % of the range of its middle.
    EXPECT_NEAR(ambient_sum / 2000, 0.5 * (k.ambient_lo + k.ambient_hi), 0.03 * (k.ambient_hi - k.ambient_lo))
        << k.preset;
    c.randomise = false;
    EXPECT_NEAR(ElevationDeg(MakeLighting(c, &rng)), 0.5 * (k.elevation_lo + k.elevation_hi), 1e-9) << k.preset;
  }
}

TEST(LightingTest, BacklitSunFacesTheCameraAndFrontLitFollowsIt) {
  // The robot looks along +y: backlit light travels towards -y (the sun beyond the row), front
  // lit towards +y.
  RenderConfig c;
  c.randomise = true;
  Rng rng(3);
  for (int i = 0; i < 500; ++i) {
    c.preset = "backlit";
    ASSERT_LT(MakeLighting(c, &rng).sun_direction.y(), 0.0);
    c.preset = "front_lit";
    ASSERT_GT(MakeLighting(c, &rng).sun_direction.y(), 0.0);
  }
}

TEST(LightingTest, RandomGroundOnlyInTheFieldScene) {
  RenderConfig c;
  c.randomise = true;
  Rng rng(5);
  std::set<Lighting::Ground> seen;
  for (int i = 0; i < 200; ++i) seen.insert(MakeLighting(c, &rng).ground);
  EXPECT_EQ(seen.size(), 1u);
  c.field_scene = true;
  for (int i = 0; i < 200; ++i) seen.insert(MakeLighting(c, &rng).ground);
  EXPECT_EQ(seen.size(), 4u);
  c.ground = "mulch";
  EXPECT_EQ(MakeLighting(c, &rng).ground, Lighting::Ground::kMulch);
}

}  // namespace
}  // namespace pomona
