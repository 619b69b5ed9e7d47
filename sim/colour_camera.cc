#include "sim/colour_camera.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace pomona {
namespace {

// Rec.709 luminance weights (linear RGB).
constexpr double kLumaR = 0.2126, kLumaG = 0.7152, kLumaB = 0.0722;
// Grey-world gains are bounded as a real AWB's are, so a frame of one colour is not forced grey.
constexpr double kMaxWhiteBalanceGain = 4.0;
// Blur circles beyond this are capped: the lens's depth of field is never that shallow here.
constexpr double kMaxDefocusRadiusPx = 8.0;
// The Gaussian levels a pixel's defocus sigma is interpolated between (0: the sharp image).
constexpr std::array<double, 5> kDefocusSigmas = {0.0, 0.5, 1.0, 2.0, 4.0};
// Sigmas below this change no 8-bit value worth the blur.
constexpr double kMinDefocusSigma = 0.05;
// Motion streaks are capped to bound the kernel (and the cost); the image is ruined long before.
constexpr double kMaxMotionBlurPx = 64.0;
// sRGB lookup: 2^14 steps keep the table's error under 0.12 of an 8-bit level even on the steep
// linear toe (slope 12.92), where 4096 steps would give 0.4.
constexpr int kSrgbTableSize = 1 << 14;

std::string SizeOf(const Image<float>& im) {
  return std::to_string(im.width) + " x " + std::to_string(im.height) + " x " + std::to_string(im.channels);
}

void CheckInputs(const Image<float>& linear, const Image<float>& depth, const CameraIntrinsics& k,
                 const ColourSensorConfig& c) {
  const int w = linear.width, h = linear.height;
  if (linear.channels != 3 || w <= 0 || h <= 0 || linear.data.size() != static_cast<size_t>(w) * h * 3) {
    throw std::invalid_argument("ApplyColourSensor: linear image must be non-empty with 3 channels, got " +
                                SizeOf(linear) + " (" + std::to_string(linear.data.size()) + " values)");
  }
  if (depth.width != w || depth.height != h || depth.channels != 1 ||
      depth.data.size() != static_cast<size_t>(w) * h) {
    throw std::invalid_argument("ApplyColourSensor: depth image is " + SizeOf(depth) + ", linear image " +
                                SizeOf(linear) + "; depth must be the same size with 1 channel");
  }
  if (k.width != w || k.height != h || !(k.fx > 0.0) || !(k.fy > 0.0)) {
    throw std::invalid_argument("ApplyColourSensor: intrinsics are " + std::to_string(k.width) + " x " +
                                std::to_string(k.height) + " (fx " + std::to_string(k.fx) + ", fy " +
                                std::to_string(k.fy) + "), linear image " + SizeOf(linear));
  }
  if (!(c.base_exposure_s > 0.0) || !(c.min_exposure_s > 0.0) || !(c.min_exposure_s <= c.max_exposure_s) ||
      !(c.max_gain >= 1.0) || !(c.full_well_e > 0.0)) {
    throw std::invalid_argument(
        "ApplyColourSensor: bad colour sensor config: base_exposure_s " + std::to_string(c.base_exposure_s) +
        ", min_exposure_s " + std::to_string(c.min_exposure_s) + ", max_exposure_s " +
        std::to_string(c.max_exposure_s) + ", max_gain " + std::to_string(c.max_gain) + ", full_well_e " +
        std::to_string(c.full_well_e));
  }
}

double SrgbEncode(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055; }

const std::array<std::uint8_t, kSrgbTableSize>& SrgbTable() {
  static const auto table = [] {
    std::array<std::uint8_t, kSrgbTableSize> t{};
    for (int i = 0; i < kSrgbTableSize; ++i) {
      t[i] = static_cast<std::uint8_t>(std::lround(255.0 * SrgbEncode(i / double(kSrgbTableSize - 1))));
    }
    return t;
  }();
  return table;
}

// 7. Clip to [0, 1] and encode: the table is indexed by the rounded linear value.
Image<std::uint8_t> EncodeSrgb(const cv::Mat& lin) {
  const auto& table = SrgbTable();
  Image<std::uint8_t> out(lin.cols, lin.rows, 3);
  const float scale = kSrgbTableSize - 1;
  for (int y = 0; y < lin.rows; ++y) {
    const float* src = lin.ptr<float>(y);
    std::uint8_t* dst = &out.data[static_cast<size_t>(y) * lin.cols * 3];
    for (int i = 0; i < lin.cols * 3; ++i) {
      const float v = src[i] > 0.0f ? std::min(src[i], 1.0f) : 0.0f;  // a NaN goes to 0 too
      dst[i] = table[static_cast<int>(v * scale + 0.5f)];
    }
  }
  return out;
}

// Runs `band(y0, y1, out)` over bands of rows, each writing the band's new rows [y0, y1) into
// `out` while reading `img` up to `reach` rows beyond them; a band's rows go back into `img` once
// the next band is done, since no later band reads them. So a filter works in place with two
// band-sized buffers instead of a second frame (fresh frame-sized buffers cost page faults that
// outweigh the filtering, and the bands stay in cache).
template <class Band>
void FilterInPlace(cv::Mat& img, int reach, Band band) {
  const int rows = std::max(32, reach);
  cv::Mat buffer[2] = {cv::Mat(rows, img.cols, img.type()), cv::Mat(rows, img.cols, img.type())};
  int pending = -1;  // the first row of the band waiting in buffer[(pending / rows) % 2]
  for (int y0 = 0; y0 < img.rows; y0 += rows) {
    const int y1 = std::min(y0 + rows, img.rows);
    cv::Mat out = buffer[(y0 / rows) % 2].rowRange(0, y1 - y0);
    band(y0, y1, out);
    if (pending >= 0) buffer[(pending / rows) % 2].copyTo(img.rowRange(pending, y0));
    pending = y0;
  }
  if (pending >= 0) {
    buffer[(pending / rows) % 2].rowRange(0, img.rows - pending).copyTo(img.rowRange(pending, img.rows));
  }
}

// 4. Per-pixel defocus from Gaussian-blurred copies at a few sigmas, interpolated linearly in sigma
// between the two levels around each pixel's own sigma (a gather blur: each pixel is blurred by its
// own depth, the usual approximation at depth edges). Kernels end at 3 sigma.
void Defocus(cv::Mat& img, const Image<float>& depth, const ColourSensorConfig& c) {
  const int w = img.cols;
  const double inv_focus = 1.0 / c.focus_m;
  auto sigma_of = [&](float z) {
    const double inv_z = z > 0.0f && std::isfinite(z) ? 1.0 / z : 0.0;  // no depth: sky, at infinity
    const double radius = std::min(c.defocus_px * std::abs(inv_z - inv_focus), kMaxDefocusRadiusPx);
    return static_cast<float>(0.5 * radius);  // a uniform disc of radius R has sigma R / 2 per axis
  };
  // |1/Z - 1/focus| is largest at the nearest or farthest depth, or at the sky.
  float z_min = std::numeric_limits<float>::infinity(), z_max = 0.0f;
  bool sky = false;
  for (const float z : depth.data) {
    if (z > 0.0f && std::isfinite(z)) {
      z_min = std::min(z_min, z);
      z_max = std::max(z_max, z);
    } else {
      sky = true;
    }
  }
  const float max_sigma = std::max({sky ? sigma_of(0.0f) : 0.0f, z_max > 0.0f ? sigma_of(z_min) : 0.0f,
                                    z_max > 0.0f ? sigma_of(z_max) : 0.0f});
  if (max_sigma < kMinDefocusSigma) return;
  // Per level: its sigma and the reciprocal of the step to the next, for the interpolation.
  std::array<float, kDefocusSigmas.size()> level_sigma, level_step;
  for (size_t l = 0; l < kDefocusSigmas.size(); ++l) {
    level_sigma[l] = static_cast<float>(kDefocusSigmas[l]);
    level_step[l] = l + 1 < kDefocusSigmas.size()
                        ? static_cast<float>(1.0 / (kDefocusSigmas[l + 1] - kDefocusSigmas[l]))
                        : 0.0f;
  }
  const int reach = static_cast<int>(std::ceil(3.0 * kDefocusSigmas.back()));
  std::vector<float> sigma;
  std::array<cv::Mat, kDefocusSigmas.size()> blurred;
  FilterInPlace(img, reach, [&](int y0, int y1, cv::Mat& out) {
    const size_t first = static_cast<size_t>(y0) * w, count = static_cast<size_t>(y1 - y0) * w;
    sigma.resize(count);
    float band_max = 0.0f;
    for (size_t i = 0; i < count; ++i) {
      sigma[i] = sigma_of(depth.data[first + i]);
      band_max = std::max(band_max, sigma[i]);
    }
    // Only the levels up to the first at or above the band's largest sigma are needed.
    const int all = static_cast<int>(kDefocusSigmas.size());
    int levels = 2;
    while (levels < all && kDefocusSigmas[levels - 1] < band_max) ++levels;
    const cv::Mat src = img.rowRange(y0, y1);  // a ROI: the blurs read the rows around it
    blurred[0] = src;
    for (int l = 1; l < levels; ++l) {
      const double level = kDefocusSigmas[l];
      const int size = 2 * static_cast<int>(std::ceil(3.0 * level)) + 1;
      cv::GaussianBlur(src, blurred[l], cv::Size(size, size), level, level, cv::BORDER_REFLECT_101);
    }
    for (int y = 0; y < y1 - y0; ++y) {
      float* dst = out.ptr<float>(y);
      const float* s = &sigma[static_cast<size_t>(y) * w];
      for (int x = 0; x < w; ++x) {
        int l = 0;
        while (l + 2 < levels && s[x] > level_sigma[l + 1]) ++l;
        const float* a = blurred[l].ptr<float>(y) + 3 * x;
        const float* b = blurred[l + 1].ptr<float>(y) + 3 * x;
        const float t = std::clamp((s[x] - level_sigma[l]) * level_step[l], 0.0f, 1.0f);
        for (int ch = 0; ch < 3; ++ch) dst[3 * x + ch] = a[ch] + t * (b[ch] - a[ch]);
      }
    }
  });
}

// The median of the valid depths (a strided sample: the median of 1 in 4 pixels is as good here).
double MedianDepth(const Image<float>& depth) {
  std::vector<float> z;
  z.reserve(depth.data.size() / 4 + 1);
  for (size_t i = 0; i < depth.data.size(); i += 4) {
    const float d = depth.data[i];
    if (d > 0.0f && std::isfinite(d)) z.push_back(d);
  }
  if (z.empty()) return 0.0;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  return z[z.size() / 2];
}

// 5. Motion blur: the image velocity of the point at the principal point, depth Z, for a camera
// moving with v and w (its optical frame): the point moves by -v - w x p in the camera, so
// du/dt = fx (-vx / Z - wy), dv/dt = fy (-vy / Z + wx). Roll (wz) and forward motion (vz) leave
// the centre still and are ignored. The streak is that velocity times the exposure time.
void MotionBlur(cv::Mat& img, const Image<float>& depth, const CameraIntrinsics& k, const CameraMotion& m,
                double exposure_s) {
  const Eigen::Vector3d& v = m.linear;
  const Eigen::Vector3d& w = m.angular;
  double inv_z = 0.0;
  if (v.x() != 0.0 || v.y() != 0.0) {
    const double z = MedianDepth(depth);
    inv_z = z > 0.0 ? 1.0 / z : 0.0;  // nothing in view: translation moves nothing at infinity
  }
  const double du = k.fx * (-v.x() * inv_z - w.y()), dv = k.fy * (-v.y() * inv_z + w.x());
  const double speed = std::hypot(du, dv);
  const double length = std::min(speed * exposure_s, kMaxMotionBlurPx);
  if (!(length >= 0.5)) return;
  const double ex = du / speed, ey = dv / speed;
  // A normalised line of `length` px centred on the pixel, splatted bilinearly from fine samples
  // so a fractional length or a slanted line is represented smoothly; point-symmetric, so
  // correlation and convolution agree.
  const int hx = static_cast<int>(std::ceil(0.5 * length * std::abs(ex))),
            hy = static_cast<int>(std::ceil(0.5 * length * std::abs(ey)));
  cv::Mat kernel = cv::Mat::zeros(2 * hy + 1, 2 * hx + 1, CV_64F);
  const int samples = std::max(16, static_cast<int>(std::ceil(8.0 * length)));
  for (int i = 0; i < samples; ++i) {
    const double t = ((i + 0.5) / samples - 0.5) * length;
    const double px = std::clamp(hx + t * ex, 0.0, 2.0 * hx), py = std::clamp(hy + t * ey, 0.0, 2.0 * hy);
    const int x0 = static_cast<int>(std::floor(px)), y0 = static_cast<int>(std::floor(py));
    const double ax = px - x0, ay = py - y0;
    const int x1 = std::min(x0 + 1, 2 * hx), y1 = std::min(y0 + 1, 2 * hy);
    kernel.at<double>(y0, x0) += (1 - ax) * (1 - ay);
    kernel.at<double>(y0, x1) += ax * (1 - ay);
    kernel.at<double>(y1, x0) += (1 - ax) * ay;
    kernel.at<double>(y1, x1) += ax * ay;
  }
  // The line touches about 2 of each row's or column's kernel cells: summing shifted copies for
  // those taps alone is far cheaper than a dense filter2D (which goes to a DFT beyond 11 x 11).
  struct Tap {
    int dx, dy;
    double weight;
  };
  std::vector<Tap> taps;
  double total = 0.0;
  for (int y = 0; y <= 2 * hy; ++y) {
    for (int x = 0; x <= 2 * hx; ++x) {
      if (kernel.at<double>(y, x) > 0.0) taps.push_back({x, y, kernel.at<double>(y, x)});
      total += kernel.at<double>(y, x);
    }
  }
  cv::Mat padded;
  FilterInPlace(img, hy, [&](int y0, int y1, cv::Mat& out) {
    // The ROI's border comes from the rows around it, reflected only at the image's own edges.
    cv::copyMakeBorder(img.rowRange(y0, y1), padded, hy, hy, hx, hx, cv::BORDER_REFLECT_101);
    out.setTo(cv::Scalar::all(0.0));
    for (const Tap& t : taps) {
      cv::scaleAdd(padded(cv::Rect(t.dx, t.dy, img.cols, y1 - y0)), t.weight / total, out, out);
    }
  });
}

// 6. Shot and read noise. A value v (after analogue gain g and white balance b) came from
// e = v / (b g) full_well_e electrons; their noise sqrt(e + read_noise_e^2) electrons is amplified
// by the same b g, so sigma_v = b sqrt(v g / (b full_well_e) + (g read_noise_e / full_well_e)^2).
// Normal approximation of the Poisson counts; a value cannot go below 0.
void AddNoise(cv::Mat& img, const Eigen::Vector3d& wb, double gain, const ColourSensorConfig& c, Rng& rng) {
  float shot[3], read[3];  // sigma_v^2 = shot v + read
  for (int ch = 0; ch < 3; ++ch) {
    shot[ch] = static_cast<float>(wb[ch] * gain / c.full_well_e);
    const double r = wb[ch] * gain * c.read_noise_e / c.full_well_e;
    read[ch] = static_cast<float>(r * r);
  }
  for (int y = 0; y < img.rows; ++y) {
    float* p = img.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x, p += 3) {
      for (int ch = 0; ch < 3; ++ch) {
        const float sd = std::sqrt(shot[ch] * std::max(p[ch], 0.0f) + read[ch]);
        p[ch] = std::max(0.0f, p[ch] + sd * static_cast<float>(rng.NormalZiggurat()));
      }
    }
  }
}

// 8. JPEG round trip; OpenCV's codec expects BGR.
void Jpeg(Image<std::uint8_t>& rgb, int quality) {
  cv::Mat view(rgb.height, rgb.width, CV_8UC3, rgb.data.data());
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    throw std::runtime_error("ApplyColourSensor: JPEG encoding failed at quality " + std::to_string(quality));
  }
  const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (decoded.rows != rgb.height || decoded.cols != rgb.width || decoded.type() != CV_8UC3) {
    throw std::runtime_error("ApplyColourSensor: JPEG decoding failed");
  }
  cv::cvtColor(decoded, view, cv::COLOR_BGR2RGB);  // writes into rgb.data: same size and type
}

}  // namespace

ColourCapture ApplyColourSensor(const Image<float>& linear, const Image<float>& depth,
                                const CameraIntrinsics& k, const ColourSensorConfig& c,
                                const CameraMotion& motion, Rng& rng) {
  CheckInputs(linear, depth, k, c);
  const int w = linear.width, h = linear.height;
  // A read-only view: OpenCV's Mat wants a non-const pointer but nothing below writes through it.
  const cv::Mat input(h, w, CV_32FC3, const_cast<float*>(linear.data.data()));
  ColourCapture capture;
  if (!c.enabled) {
    capture.exposure_s = c.base_exposure_s;
    capture.rgb = EncodeSrgb(input);
    return capture;
  }

  // Channel means of the render, in double: they give both the metering and the grey world.
  double sum_r = 0.0, sum_g = 0.0, sum_b = 0.0;  // scalars, so they stay in registers
  for (size_t i = 0; i < linear.data.size(); i += 3) {
    sum_r += linear.data[i];
    sum_g += linear.data[i + 1];
    sum_b += linear.data[i + 2];
  }
  const double n = static_cast<double>(w) * h;
  const Eigen::Vector3d mean(sum_r / n, sum_g / n, sum_b / n);

  // 1. Exposure time first (it costs no noise), then gain; a black frame takes both limits.
  const double luminance = kLumaR * mean[0] + kLumaG * mean[1] + kLumaB * mean[2];
  const double wanted = luminance > 0.0 ? c.ae_target / luminance
                                         : c.max_exposure_s / c.base_exposure_s * c.max_gain;
  capture.exposure_s = std::clamp(c.base_exposure_s * wanted, c.min_exposure_s, c.max_exposure_s);
  capture.gain = std::clamp(wanted * c.base_exposure_s / capture.exposure_s, 1.0, c.max_gain);
  const double scale = capture.exposure_s / c.base_exposure_s * capture.gain;

  // 2. Grey world on the scaled means (the scale cancels in the ratios); green is the reference.
  for (int ch = 0; ch < 3; ++ch) {
    if (ch == 1 || !(mean[ch] > 0.0) || !(mean[1] > 0.0)) continue;
    const double g = std::pow(mean[1] / mean[ch], c.awb_strength);
    capture.white_balance[ch] = std::clamp(g, 1.0 / kMaxWhiteBalanceGain, kMaxWhiteBalanceGain);
  }

  // 1-3 in one pass: exposure, gain, white balance and vignetting are all per-pixel factors.
  // 3. The cos^4 law of a lens with this field of view, rescaled to reach 1 - vignetting at the
  // farthest corner: factor = 1 - a (1 - cos^4 theta) with a = vignetting / (1 - cos^4 theta_corner),
  // where cos^4 theta = 1 / (1 + tan^2 theta)^2 and tan^2 theta = xn^2 + yn^2 (normalised image
  // coordinates, one term per column and one per row).
  std::vector<double> xn2(w), yn2(h);
  for (int x = 0; x < w; ++x) xn2[x] = std::pow((x - k.cx) / k.fx, 2);
  for (int y = 0; y < h; ++y) yn2[y] = std::pow((y - k.cy) / k.fy, 2);
  auto fall = [](double t2) { return 1.0 - 1.0 / ((1.0 + t2) * (1.0 + t2)); };
  const double corner = std::max(std::max(fall(xn2[0] + yn2[0]), fall(xn2[w - 1] + yn2[0])),
                                 std::max(fall(xn2[0] + yn2[h - 1]), fall(xn2[w - 1] + yn2[h - 1])));
  const double a = c.vignetting > 0.0 && corner > 0.0 ? c.vignetting / corner : 0.0;
  double factor[3];
  for (int ch = 0; ch < 3; ++ch) factor[ch] = scale * capture.white_balance[ch];
  cv::Mat img(h, w, CV_32FC3);
  for (int y = 0; y < h; ++y) {
    const float* src = input.ptr<float>(y);
    float* dst = img.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const double t = 1.0 + xn2[x] + yn2[y];
      const double vignette = 1.0 - a + a / (t * t);
      for (int ch = 0; ch < 3; ++ch) {
        dst[3 * x + ch] = static_cast<float>(src[3 * x + ch] * factor[ch] * vignette);
      }
    }
  }

  if (c.defocus_px > 0.0) Defocus(img, depth, c);
  if (c.motion_blur) MotionBlur(img, depth, k, motion, capture.exposure_s);
  if (c.noise) {
    Rng noise = rng.Fork("colour_noise");
    AddNoise(img, capture.white_balance, capture.gain, c, noise);
  }
  capture.rgb = EncodeSrgb(img);
  if (c.jpeg_quality > 0) Jpeg(capture.rgb, c.jpeg_quality);
  return capture;
}

}  // namespace pomona
