#include "sim/d435_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace pomona {
namespace {

// A synthetic frame: a flat plane facing the camera at depth z.
RgbdFrame Plane(double z, int w = 640, int h = 480) {
  RgbdFrame f;
  f.intrinsics = CameraIntrinsics::FromHorizontalFov(w, h, 69.0 * M_PI / 180.0);
  f.depth = Image<float>(w, h, 1, static_cast<float>(z));
  f.instances = Image<std::uint16_t>(w, h, 1, instance::kGround);
  f.rgb = Image<std::uint8_t>(w, h, 3, 100);
  return f;
}

TEST(D435NoiseTest, AxialSigmaMatchesTheStereoFormula) {
  SensorConfig c;
  for (double z : {0.5, 1.0, 2.0}) {
    const RgbdFrame f = Plane(z);
    Rng rng(5, "test");
    const Image<float> dut = ApplyD435Noise(f, c, rng);
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int y = 0; y < dut.height; ++y) {
      for (int x = 0; x < dut.width; ++x) {
        const float v = dut.at(x, y);
        if (v <= 0) continue;
        sum += v;
        sum2 += v * v;
        ++n;
      }
    }
    ASSERT_GT(n, 100000);
    const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
    const double expected = z * z * c.subpixel / (f.intrinsics.fx * c.baseline_m);
    EXPECT_NEAR(sigma, expected, 0.2 * expected) << "z = " << z;
    EXPECT_NEAR(mean, z, 0.002);
  }
}

// Lateral jitter: on a frame whose ideal depth codes each pixel's column and row, the column and
// row a noisy pixel shows are off by round(N(0, lateral_px)): 0 with P(|Z| < 0.5 / 0.4) = 0.789,
// +-1 with 0.105 each, +-2 with 8.8e-5 each (in x and y alike).
TEST(D435NoiseTest, LateralJitterShiftsByTheRoundedNormal) {
  SensorConfig c;
  c.noise = true;
  c.subpixel = 0.0;
  c.stereo_occlusion = false;
  c.edge_holes = c.flying_pixels = c.thin_dropout = c.dropout_patches = 0.0;
  c.quantisation_m = 0.0;
  c.edge_threshold = 1.0;
  RgbdFrame f = Plane(1.0);
  for (int y = 0; y < f.depth.height; ++y) {
    for (int x = 0; x < f.depth.width; ++x) f.depth.at(x, y) = static_cast<float>(1.0 + 1e-3 * x + 1e-6 * y);
  }
  Rng rng(3, "test");
  const Image<float> dut = ApplyD435Noise(f, c, rng);
  std::map<int, int> dx, dy;
  int n = 0;
  for (int y = 10; y < f.depth.height - 10; ++y) {
    for (int x = 10; x < f.depth.width - 10; ++x) {
      const double v = dut.at(x, y) - 1.0;
      const int col = static_cast<int>(std::floor(v / 1e-3 + 0.01));  // v = 1e-3 col + 1e-6 row
      const int row = static_cast<int>(std::lround((v - 1e-3 * col) / 1e-6));
      ++dx[col - x], ++dy[row - y], ++n;
    }
  }
  for (auto* h : {&dx, &dy}) {
    EXPECT_NEAR((*h)[0] / double(n), 0.789, 0.005);
    EXPECT_NEAR((*h)[1] / double(n), 0.105, 0.004);
    EXPECT_NEAR((*h)[-1] / double(n), 0.105, 0.004);
    EXPECT_NEAR(((*h)[2] + (*h)[-2]) / double(n), 1.77e-4, 0.8e-4);  // about 51 of 290000
  }
}

TEST(D435NoiseTest, LeftBandHasTheDisparityWidth) {
  SensorConfig c;
  c.dropout_patches = 0.0;
  for (double z : {0.5, 1.0, 2.0}) {
    const RgbdFrame f = Plane(z);
    Rng rng(9, "test");
    const Image<float> dut = ApplyD435Noise(f, c, rng);
    const double expected = f.intrinsics.fx * c.baseline_m / z;
    for (int y : {10, 240, 470}) {
      int band = 0;
      while (band < dut.width && dut.at(band, y) == 0.0f) ++band;
      EXPECT_NEAR(band, expected, 1.5) << "z = " << z << " row " << y;
    }
  }
}

TEST(D435NoiseTest, ForegroundCastsAStereoShadowOnItsLeft) {
  SensorConfig c;
  c.dropout_patches = 0.0;
  c.lateral_px = 0.0;
  c.edge_holes = 0.0;
  c.flying_pixels = 0.0;
  RgbdFrame f = Plane(1.5);
  for (int y = 200; y < 280; ++y) {
    for (int x = 300; x < 380; ++x) {
      f.depth.at(x, y) = 0.5f;
      f.instances.at(x, y) = 7;  // a fruit
    }
  }
  Rng rng(2, "test");
  const Image<float> dut = ApplyD435Noise(f, c, rng);
  const double fb = f.intrinsics.fx * c.baseline_m;
  const double shadow = fb / 0.5 - fb / 1.5;
  int holes = 0;
  for (int x = 299; x >= 0 && dut.at(x, 240) == 0.0f; --x) ++holes;
  EXPECT_NEAR(holes, shadow, 1.5);
  EXPECT_GT(dut.at(385, 240), 0.0f);  // nothing missing to its right
  EXPECT_GT(dut.at(340, 240), 0.0f);  // the foreground itself keeps its depth
}

TEST(D435NoiseTest, NoiseOffGivesTheIdealDepth) {
  SensorConfig c;
  c.noise = false;
  const RgbdFrame f = Plane(0.8);
  Rng rng(1);
  EXPECT_EQ(ApplyD435Noise(f, c, rng).data, f.depth.data);
}

TEST(D435NoiseTest, SameSeedSameImage) {
  SensorConfig c;
  c.sunlight = 0.5;
  const RgbdFrame f = Plane(1.1);
  Rng a(4, "sensor_noise"), b(4, "sensor_noise"), other(5, "sensor_noise");
  const Image<float> da = ApplyD435Noise(f, c, a);
  EXPECT_EQ(da.data, ApplyD435Noise(f, c, b).data);
  EXPECT_NE(da.data, ApplyD435Noise(f, c, other).data);
}

TEST(D435NoiseTest, RangeLimitsAndQuantisation) {
  SensorConfig c;
  const RgbdFrame near = Plane(0.1);  // nearer than MinZ = f B / 126 (about 0.18 m)
  Rng rng(3);
  for (float v : ApplyD435Noise(near, c, rng).data) ASSERT_EQ(v, 0.0f);
  const Image<float> dut = ApplyD435Noise(Plane(0.7), c, rng);
  for (float v : dut.data) {
    if (v > 0) {
      ASSERT_NEAR(v * 1000.0, std::round(v * 1000.0), 1e-3);
    }
  }
}

TEST(D435NoiseTest, ThinStructuresAndSunlightLoseDepth) {
  SensorConfig c;
  c.dropout_patches = 0.0;
  RgbdFrame f = Plane(1.0);
  for (int y = 100; y < 300; ++y) f.instances.at(320, y) = instance::kWood;  // a 1 px twig
  Rng rng(8);
  const Image<float> dut = ApplyD435Noise(f, c, rng);
  int lost = 0;
  for (int y = 100; y < 300; ++y) lost += dut.at(320, y) == 0.0f;
  EXPECT_NEAR(lost / 200.0, c.thin_dropout, 0.12);

  f = Plane(1.0);
  f.rgb = Image<std::uint8_t>(f.rgb.width, f.rgb.height, 3, 250);  // bright sunlit surface
  auto missing = [&](double sunlight) {
    SensorConfig s = c;
    s.sunlight = sunlight;
    Rng r(8);
    int n = 0;
    for (float v : ApplyD435Noise(f, s, r).data) n += v == 0.0f;
    return n;
  };
  EXPECT_GT(missing(0.8), missing(0.0) + 100000);
}

}  // namespace
}  // namespace pomona
