#include "sim/colour_camera.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

namespace pomona {
namespace {

// The D435's colour camera: 69 x 42 degrees.
CameraIntrinsics Intrinsics(int w, int h) {
  return CameraIntrinsics::FromHorizontalFov(w, h, 69.0 * M_PI / 180.0);
}

// Everything but auto-exposure off: the 8-bit image is then the sRGB of the scaled render. The
// tests' figures are for a mid-grey target (0.18), whatever the scenario default.
ColourSensorConfig AutoExposureOnly() {
  ColourSensorConfig c;
  c.enabled = true;
  c.ae_target = 0.18;
  c.awb_strength = 0.0;
  c.vignetting = 0.0;
  c.defocus_px = 0.0;
  c.motion_blur = false;
  c.noise = false;
  c.jpeg_quality = 0;
  return c;
}

Image<float> Flat(int w, int h, float r, float g, float b) {
  Image<float> im(w, h, 3);
  for (size_t i = 0; i < im.data.size(); i += 3) {
    im.data[i] = r;
    im.data[i + 1] = g;
    im.data[i + 2] = b;
  }
  return im;
}
Image<float> Flat(int w, int h, float v) { return Flat(w, h, v, v, v); }

// A step from `lo` (left half) to `hi` (right half): a vertical edge.
Image<float> VerticalEdge(int w, int h, float lo, float hi) {
  Image<float> im(w, h, 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) im.at(x, y, c) = x < w / 2 ? lo : hi;
    }
  }
  return im;
}
// A step from `lo` (top half) to `hi` (bottom half): a horizontal edge.
Image<float> HorizontalEdge(int w, int h, float lo, float hi) {
  Image<float> im(w, h, 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) im.at(x, y, c) = y < h / 2 ? lo : hi;
    }
  }
  return im;
}

ColourCapture Capture(const Image<float>& linear, const Image<float>& depth, const ColourSensorConfig& c,
                      const CameraMotion& motion = {}, std::uint64_t seed = 1) {
  Rng rng(seed, "colour_camera_test");
  return ApplyColourSensor(linear, depth, Intrinsics(linear.width, linear.height), c, motion, rng);
}
ColourCapture Capture(const Image<float>& linear, float depth, const ColourSensorConfig& c,
                      const CameraMotion& motion = {}, std::uint64_t seed = 1) {
  return Capture(linear, Image<float>(linear.width, linear.height, 1, depth), c, motion, seed);
}

// The sRGB transfer curve and its inverse, written out here independently of the module.
double Srgb(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055; }
double SrgbSlope(double v) { return v <= 0.0031308 ? 12.92 : 1.055 / 2.4 * std::pow(v, 1.0 / 2.4 - 1.0); }
double Level(double linear) { return 255.0 * Srgb(std::clamp(linear, 0.0, 1.0)); }
double Linear(int level) {
  const double s = level / 255.0;
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}

// Mean 8-bit value of channel `ch` (-1: all) over rows [y0, y1).
double Mean(const Image<std::uint8_t>& im, int ch = -1, int y0 = 0, int y1 = -1) {
  if (y1 < 0) y1 = im.height;
  double sum = 0.0;
  long n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = 0; x < im.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        if (ch >= 0 && c != ch) continue;
        sum += im.at(x, y, c);
        ++n;
      }
    }
  }
  return sum / n;
}

double StdDev(const Image<std::uint8_t>& im, int ch) {
  const double mean = Mean(im, ch);
  double sum2 = 0.0;
  long n = 0;
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      const double d = im.at(x, y, ch) - mean;
      sum2 += d * d;
      ++n;
    }
  }
  return std::sqrt(sum2 / n);
}

// An edge's 10-90 % width: the pixels of a line (a row with `along_x`, else a column through the
// centre) whose linear green lies strictly between 10 % and 90 % of the step. A sharp step has 0;
// a Gaussian of sigma s about 2.56 s; a box of length L about 0.8 L.
int EdgeWidth(const Image<std::uint8_t>& im, bool along_x) {
  const int n = along_x ? im.width : im.height;
  auto value = [&](int i) {
    return along_x ? Linear(im.at(i, im.height / 2, 1)) : Linear(im.at(im.width / 2, i, 1));
  };
  const double lo = value(2), hi = value(n - 3);
  int width = 0;
  for (int i = 0; i < n; ++i) {
    const double f = (value(i) - lo) / (hi - lo);
    if (f > 0.1 && f < 0.9) ++width;
  }
  return width;
}

void ExpectInvalid(const std::function<void()>& f, const std::string& message_part) {
  try {
    f();
    ADD_FAILURE() << "no std::invalid_argument (expected one naming \"" << message_part << "\")";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(message_part), std::string::npos) << e.what();
  }
}

// Uniform grey frames: the exposure (then the gain) takes the mean luminance to ae_target, so the
// 8-bit mean is the sRGB of ae_target (0.18: 117.6) within 2 levels.
TEST(ColourCameraTest, AutoExposureBringsAGreyFrameToTheTarget) {
  const ColourSensorConfig c = AutoExposureOnly();
  const double target = Level(c.ae_target);
  {
    const ColourCapture dut = Capture(Flat(160, 120, 0.05f), 0.8f, c);
    EXPECT_NEAR(dut.exposure_s, c.base_exposure_s * 0.18 / 0.05, 1e-9);  // inside the limits: 14.4 ms
    EXPECT_EQ(dut.gain, 1.0);
    EXPECT_NEAR(Mean(dut.rgb), target, 2.0);
  }
  {
    // Past max_exposure_s the gain makes up the rest.
    const ColourCapture dut = Capture(Flat(160, 120, 0.01f), 0.8f, c);
    EXPECT_EQ(dut.exposure_s, c.max_exposure_s);
    EXPECT_NEAR(dut.gain, 18.0 * c.base_exposure_s / c.max_exposure_s, 1e-6);  // 0.01f is not 0.01
    EXPECT_NEAR(Mean(dut.rgb), target, 2.0);
  }
  {
    // Below min_exposure_s (and gain 1) a very bright frame saturates.
    const ColourCapture dut = Capture(Flat(160, 120, 100.0f), 0.8f, c);
    EXPECT_EQ(dut.exposure_s, c.min_exposure_s);
    EXPECT_EQ(dut.gain, 1.0);
    EXPECT_EQ(Mean(dut.rgb), 255.0);
  }
}

// Average metering over the whole frame: a bright sky (a quarter of the frame at 1.5) raises the
// mean luminance to 0.405, so the canopy (0.04) comes out at 0.04 x 0.18 / 0.405 = 0.018 (36
// levels) instead of 0.18 (118 levels) when it fills the frame; within 2 levels.
TEST(ColourCameraTest, BrightSkyInViewDarkensTheCanopy) {
  const ColourSensorConfig c = AutoExposureOnly();
  const int w = 160, h = 120, sky_rows = h / 4;
  const Image<float> canopy = Flat(w, h, 0.04f);
  Image<float> with_sky = canopy;
  Image<float> depth(w, h, 1, 0.8f);
  for (int y = 0; y < sky_rows; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int ch = 0; ch < 3; ++ch) with_sky.at(x, y, ch) = 1.5f;
      depth.at(x, y) = 0.0f;
    }
  }
  const ColourCapture alone = Capture(canopy, 0.8f, c);
  const ColourCapture dut = Capture(with_sky, depth, c);
  EXPECT_LT(dut.exposure_s, alone.exposure_s);
  const double canopy_alone = Mean(alone.rgb), canopy_with_sky = Mean(dut.rgb, -1, sky_rows, h);
  EXPECT_NEAR(canopy_alone, Level(0.18), 2.0);
  EXPECT_NEAR(canopy_with_sky, Level(0.04 * 0.18 / (0.75 * 0.04 + 0.25 * 1.5)), 2.0);
  EXPECT_LT(canopy_with_sky, canopy_alone - 60.0);
}

// Dusk: a frame at 1e-4 would need 1800x; it gets max_exposure_s and max_gain (66.6x together),
// so it comes out at 0.0067 (19 levels, within 2) rather than mid grey. A black frame takes the
// same limits and stays black.
TEST(ColourCameraTest, DuskHitsTheLimitsAndStaysDark) {
  const ColourSensorConfig c = AutoExposureOnly();
  const ColourCapture dut = Capture(Flat(160, 120, 1e-4f), 0.8f, c);
  EXPECT_EQ(dut.exposure_s, c.max_exposure_s);
  EXPECT_EQ(dut.gain, c.max_gain);
  EXPECT_NEAR(Mean(dut.rgb), Level(1e-4 * c.max_exposure_s / c.base_exposure_s * c.max_gain), 2.0);
  EXPECT_LT(Mean(dut.rgb), 40.0);

  const ColourCapture black = Capture(Flat(160, 120, 0.0f), 0.8f, c);
  EXPECT_EQ(black.exposure_s, c.max_exposure_s);
  EXPECT_EQ(black.gain, c.max_gain);
  EXPECT_EQ(Mean(black.rgb), 0.0);
}

// Grey world on a tinted grey (0.2, 0.15, 0.1): gains (0.75, 1, 1.5)^strength, green 1. With
// strength 1 the channels come out equal (within 1 level); with 0 they keep the tint, each the
// sRGB of its scaled value (within 1 level).
TEST(ColourCameraTest, WhiteBalancePullsATintToNeutral) {
  const Image<float> tinted = Flat(160, 120, 0.2f, 0.15f, 0.1f);
  ColourSensorConfig c = AutoExposureOnly();
  c.awb_strength = 1.0;
  ColourCapture dut = Capture(tinted, 0.8f, c);
  EXPECT_NEAR(dut.white_balance.x(), 0.75, 1e-6);
  EXPECT_EQ(dut.white_balance.y(), 1.0);
  EXPECT_NEAR(dut.white_balance.z(), 1.5, 1e-6);
  EXPECT_NEAR(Mean(dut.rgb, 0), Mean(dut.rgb, 1), 1.0);
  EXPECT_NEAR(Mean(dut.rgb, 2), Mean(dut.rgb, 1), 1.0);

  c.awb_strength = 0.0;
  dut = Capture(tinted, 0.8f, c);
  EXPECT_EQ(dut.white_balance, Eigen::Vector3d::Ones());
  const double scale = dut.exposure_s / c.base_exposure_s * dut.gain;
  EXPECT_NEAR(Mean(dut.rgb, 0), Level(0.2 * scale), 1.0);
  EXPECT_NEAR(Mean(dut.rgb, 1), Level(0.15 * scale), 1.0);
  EXPECT_NEAR(Mean(dut.rgb, 2), Level(0.1 * scale), 1.0);
  EXPECT_GT(Mean(dut.rgb, 0) - Mean(dut.rgb, 2), 30.0);

  c.awb_strength = 0.5;
  dut = Capture(tinted, 0.8f, c);
  EXPECT_NEAR(dut.white_balance.x(), std::sqrt(0.75), 1e-6);
  EXPECT_NEAR(dut.white_balance.z(), std::sqrt(1.5), 1e-6);
}

// A flat 0.5 frame at ae_target 0.5 (scale 1, nothing clips): in linear light each corner is
// 1 - vignetting of the centre. Decoding 8 bits costs up to 0.7 % per value here, so the ratio is
// checked to 0.015. The fall-off only grows towards the corner.
TEST(ColourCameraTest, VignettingDimsTheCornersByItsFraction) {
  ColourSensorConfig c = AutoExposureOnly();
  c.ae_target = 0.5;
  c.vignetting = 0.3;
  const int w = 320, h = 240;
  const ColourCapture dut = Capture(Flat(w, h, 0.5f), 0.8f, c);
  const double centre = Linear(dut.rgb.at(w / 2, h / 2, 1));
  EXPECT_NEAR(centre, 0.5, 0.005);
  const std::pair<int, int> corners[] = {{0, 0}, {w - 1, 0}, {0, h - 1}, {w - 1, h - 1}};
  for (const auto& [x, y] : corners) {
    EXPECT_NEAR(Linear(dut.rgb.at(x, y, 1)) / centre, 1.0 - c.vignetting, 0.015) << x << ", " << y;
  }
  for (int i = 1; i < h / 2; ++i) {
    const int x = w / 2 - i * w / h, y = h / 2 - i;
    EXPECT_LE(dut.rgb.at(x, y, 1), dut.rgb.at(x + w / h, y + 1, 1)) << x << ", " << y;
  }

  c.vignetting = 0.0;
  const ColourCapture flat = Capture(Flat(w, h, 0.5f), 0.8f, c);
  EXPECT_EQ(flat.rgb.at(0, 0, 1), flat.rgb.at(w / 2, h / 2, 1));
}

// Defocus (default 1.5 px of blur radius per dioptre, focus at 0.8 m; sigma = radius / 2): an edge
// at 0.8 m stays sharp (10-90 % width 0 or 1 px); at 0.2 m (3.75 dioptres, radius 5.6 px, sigma
// 2.8: width about 7) it is blurred to at least 5; at 5 cm the radius caps at 8 px (sigma 4:
// width about 10, at most 12); the sky, at infinity, blurs too (defocus 4 px per dioptre there:
// sigma 2.5).
TEST(ColourCameraTest, DefocusBlursAnEdgeAwayFromTheFocus) {
  ColourSensorConfig c = AutoExposureOnly();
  c.defocus_px = 1.5;
  const Image<float> edge = VerticalEdge(200, 100, 0.05f, 0.3f);
  EXPECT_LE(EdgeWidth(Capture(edge, 0.8f, c).rgb, true), 1);
  const int near = EdgeWidth(Capture(edge, 0.2f, c).rgb, true);
  EXPECT_GE(near, 5);
  EXPECT_LE(near, 9);
  const int capped = EdgeWidth(Capture(edge, 0.05f, c).rgb, true);
  EXPECT_GE(capped, 8);
  EXPECT_LE(capped, 12);
  c.defocus_px = 4.0;
  EXPECT_GE(EdgeWidth(Capture(edge, 0.0f, c).rgb, true), 4);

  c.defocus_px = 0.0;
  EXPECT_LE(EdgeWidth(Capture(edge, 0.2f, c).rgb, true), 1);
}

// Motion blur on a dark frame (exposure max_exposure_s): a yaw rate giving a 10 px streak blurs a
// vertical edge to a 10-90 % width of about 8 (7 to 10) and leaves a horizontal edge sharp (0 or
// 1 px); pitch does the opposite; a sideways speed v at the median depth Z blurs as a yaw rate of
// v / Z does. Off, or without motion, the edges stay sharp; in a bright frame (exposure 8x
// shorter) the same yaw rate hardly blurs.
TEST(ColourCameraTest, MotionBlursAlongTheMotionOnly) {
  ColourSensorConfig c = AutoExposureOnly();
  c.motion_blur = true;
  const int w = 200, h = 100;
  const float z = 0.8f;
  const Image<float> vertical = VerticalEdge(w, h, 0.005f, 0.03f);
  const Image<float> horizontal = HorizontalEdge(w, h, 0.005f, 0.03f);
  const ColourCapture still = Capture(vertical, z, c);
  EXPECT_LE(EdgeWidth(still.rgb, true), 1);
  const double fx = Intrinsics(w, h).fx, rate = 10.0 / (fx * still.exposure_s);  // rad/s

  CameraMotion yaw;
  yaw.angular = Eigen::Vector3d(0.0, rate, 0.0);
  const int yaw_width = EdgeWidth(Capture(vertical, z, c, yaw).rgb, true);
  EXPECT_GE(yaw_width, 7);
  EXPECT_LE(yaw_width, 10);
  EXPECT_LE(EdgeWidth(Capture(horizontal, z, c, yaw).rgb, false), 1);

  CameraMotion pitch;
  pitch.angular = Eigen::Vector3d(rate, 0.0, 0.0);
  EXPECT_GE(EdgeWidth(Capture(horizontal, z, c, pitch).rgb, false), 7);
  EXPECT_LE(EdgeWidth(Capture(vertical, z, c, pitch).rgb, true), 1);

  CameraMotion sideways;
  sideways.linear = Eigen::Vector3d(rate * z, 0.0, 0.0);
  EXPECT_EQ(EdgeWidth(Capture(vertical, z, c, sideways).rgb, true), yaw_width);
  EXPECT_LE(EdgeWidth(Capture(horizontal, z, c, sideways).rgb, false), 1);

  c.motion_blur = false;
  EXPECT_LE(EdgeWidth(Capture(vertical, z, c, yaw).rgb, true), 1);

  c.motion_blur = true;
  const Image<float> bright = VerticalEdge(w, h, 0.05f, 0.3f);
  EXPECT_LE(EdgeWidth(Capture(bright, z, c, yaw).rgb, true), 2);
}

// Shot and read noise on flat patches (400 x 300 x 3 = 360000 samples): the 8-bit std dev matches
// the model's sigma = b sqrt(v g / (b full_well_e) + (g read_noise_e / full_well_e)^2) (value v,
// gain g, white balance b) carried through the sRGB slope, plus the rounding's 1/12 level^2,
// within 10 %; the mean stays put (within 0.5 level). Three patches: gain 1, gain 2.16 (dark, so
// noisier), and a tint white-balanced at strength 1 (so blue, gained 1.5, is the noisiest).
TEST(ColourCameraTest, NoiseMatchesTheShotAndReadModel) {
  ColourSensorConfig c = AutoExposureOnly();
  c.noise = true;
  struct Patch {
    Eigen::Vector3f rgb;
    double awb_strength;
  };
  for (const Patch& p : {Patch{{0.18f, 0.18f, 0.18f}, 0.0}, Patch{{0.01f, 0.01f, 0.01f}, 0.0},
                         Patch{{0.2f, 0.15f, 0.1f}, 1.0}}) {
    c.awb_strength = p.awb_strength;
    const Image<float> patch = Flat(400, 300, p.rgb.x(), p.rgb.y(), p.rgb.z());
    const ColourCapture dut = Capture(patch, 0.8f, c);
    c.noise = false;
    const ColourCapture clean = Capture(patch, 0.8f, c);
    c.noise = true;
    const double scale = dut.exposure_s / c.base_exposure_s * dut.gain;
    for (int ch = 0; ch < 3; ++ch) {
      const double b = dut.white_balance[ch], v = p.rgb[ch] * scale * b;
      const double read = dut.gain * c.read_noise_e / c.full_well_e;
      const double sigma = b * std::sqrt(v * dut.gain / (b * c.full_well_e) + read * read);
      const double expected = std::hypot(255.0 * SrgbSlope(v) * sigma, std::sqrt(1.0 / 12.0));
      EXPECT_NEAR(StdDev(dut.rgb, ch), expected, 0.1 * expected)
          << "patch " << p.rgb.transpose() << ", ch " << ch;
      EXPECT_NEAR(Mean(dut.rgb, ch), Mean(clean.rgb, ch), 0.5);
      EXPECT_EQ(StdDev(clean.rgb, ch), 0.0);
    }
    if (p.awb_strength == 1.0) {
      EXPECT_GT(StdDev(dut.rgb, 2), 1.2 * StdDev(dut.rgb, 0));
    }
  }
}

// A textured scene with everything on (defaults: noise, vignetting, defocus, motion, JPEG 90).
TEST(ColourCameraTest, SameSeedSameBytesOtherSeedOtherBytes) {
  const int w = 160, h = 120;
  Image<float> scene(w, h, 3), depth(w, h, 1);
  Rng texture(11);
  for (auto& v : scene.data) v = static_cast<float>(texture.Uniform(0.0, 0.4));
  for (auto& z : depth.data) z = static_cast<float>(texture.Uniform(0.3, 2.0));
  ColourSensorConfig c;
  c.enabled = true;
  CameraMotion motion;
  motion.angular = Eigen::Vector3d(0.2, 0.3, 0.1);
  motion.linear = Eigen::Vector3d(0.1, 0.0, 0.05);
  const ColourCapture a = Capture(scene, depth, c, motion, 5), b = Capture(scene, depth, c, motion, 5);
  EXPECT_EQ(a.rgb.data, b.rgb.data);
  EXPECT_EQ(a.exposure_s, b.exposure_s);
  EXPECT_EQ(a.gain, b.gain);
  EXPECT_EQ(a.white_balance, b.white_balance);
  const ColourCapture other = Capture(scene, depth, c, motion, 6);
  EXPECT_NE(a.rgb.data, other.rgb.data);
}

// A smooth red-orange texture with fine detail: quality 0 gives the plain encoding (each value the
// sRGB of the scaled render within 1 level, the table's rounding); quality 50 changes pixels but
// keeps every channel's mean within 2 levels (a red-blue swap would move them by about 100).
TEST(ColourCameraTest, JpegChangesDetailNotMeans) {
  const int w = 160, h = 120;
  Image<float> scene(w, h, 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float detail = ((x / 2 + y / 2) % 2) ? 0.03f : 0.0f;
      scene.at(x, y, 0) = 0.35f + 0.1f * std::sin(x / 9.0f) + detail;
      scene.at(x, y, 1) = 0.12f + 0.05f * std::cos(y / 7.0f) + detail;
      scene.at(x, y, 2) = 0.02f + detail;
    }
  }
  ColourSensorConfig c = AutoExposureOnly();
  c.jpeg_quality = 0;
  const ColourCapture plain = Capture(scene, 0.8f, c);
  const double scale = plain.exposure_s / c.base_exposure_s * plain.gain;
  int worst = 0;
  for (size_t i = 0; i < scene.data.size(); ++i) {
    const long expected = std::lround(Level(scene.data[i] * scale));
    worst = std::max(worst, static_cast<int>(std::abs(plain.rgb.data[i] - expected)));
  }
  EXPECT_LE(worst, 1);

  c.jpeg_quality = 50;
  const ColourCapture dut = Capture(scene, 0.8f, c);
  EXPECT_NE(dut.rgb.data, plain.rgb.data);
  ASSERT_GT(Mean(plain.rgb, 0) - Mean(plain.rgb, 2), 100.0);
  for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(Mean(dut.rgb, ch), Mean(plain.rgb, ch), 2.0) << "ch " << ch;
}

TEST(ColourCameraTest, DisabledOnlyEncodes) {
  ColourSensorConfig c;
  c.enabled = false;
  const ColourCapture dut = Capture(Flat(64, 48, 0.5f, 2.0f, 0.1f), 0.8f, c);
  EXPECT_EQ(dut.exposure_s, c.base_exposure_s);
  EXPECT_EQ(dut.gain, 1.0);
  EXPECT_EQ(dut.white_balance, Eigen::Vector3d::Ones());
  EXPECT_NEAR(dut.rgb.at(0, 0, 0), Level(0.5), 1.0);
  EXPECT_EQ(dut.rgb.at(0, 0, 1), 255);
  EXPECT_NEAR(dut.rgb.at(63, 47, 2), Level(0.1), 1.0);
}

TEST(ColourCameraTest, SizeMismatchThrows) {
  const ColourSensorConfig c = AutoExposureOnly();
  const Image<float> linear = Flat(64, 48, 0.2f);
  const CameraIntrinsics k = Intrinsics(64, 48);
  Rng rng(1);
  ExpectInvalid([&] { ApplyColourSensor(linear, Image<float>(63, 48, 1), k, c, {}, rng); },
                "depth image is 63 x 48");
  ExpectInvalid([&] { ApplyColourSensor(linear, Image<float>(64, 48, 3), k, c, {}, rng); }, "1 channel");
  ExpectInvalid([&] { ApplyColourSensor(Image<float>(64, 48, 1), Image<float>(64, 48, 1), k, c, {}, rng); },
                "3 channels");
  ExpectInvalid([&] { ApplyColourSensor(linear, Image<float>(64, 48, 1), Intrinsics(640, 480), c, {}, rng); },
                "intrinsics are 640 x 480");
  ExpectInvalid([&] { ApplyColourSensor(Image<float>(), Image<float>(), Intrinsics(1, 1), c, {}, rng); },
                "non-empty");
}

}  // namespace
}  // namespace pomona
