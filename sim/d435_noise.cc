#include "sim/d435_noise.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace pomona {
namespace {

bool IsThinClass(std::uint16_t id) {
  return id == instance::kLeaf || id == instance::kWood || id == instance::kTrellis;
}

}  // namespace

Image<float> ApplyD435Noise(const RgbdFrame& frame, const SensorConfig& c, Rng& rng) {
  const Image<float>& ideal = frame.depth;
  if (!c.noise) return ideal;
  const int w = ideal.width, h = ideal.height;
  const double fb = frame.intrinsics.fx * c.baseline_m;  // px * m
  const Image<std::uint16_t>& ids = frame.instances;
  const bool have_ids = ids.width == w && ids.height == h;

  // 1. Lateral jitter: each pixel reads the ideal depth round(N(0, lateral_px)) px away in x and
  // in y, both offsets from one 64-bit draw through the rounded normal's cumulative table.
  Image<float> z = c.lateral_px > 0.0 ? Image<float>(w, h) : ideal;
  if (c.lateral_px > 0.0) {
    const int reach = static_cast<int>(std::ceil(0.5 + 6.0 * c.lateral_px));
    std::vector<std::uint64_t> cdf;  // 2^32 P(round(N) <= k), k = -reach .. reach - 1
    for (int k = -reach; k < reach; ++k) {
      const double p = 0.5 * std::erfc(-(k + 0.5) / (c.lateral_px * std::sqrt(2.0)));
      cdf.push_back(static_cast<std::uint64_t>(std::ldexp(p, 32)));
    }
    const std::uint64_t zero_lo = cdf[reach - 1], zero_hi = cdf[reach];  // offset 0: most draws
    auto offset = [&](std::uint64_t u32) {
      if (u32 >= zero_lo && u32 < zero_hi) return 0;
      return static_cast<int>(std::upper_bound(cdf.begin(), cdf.end(), u32) - cdf.begin()) - reach;
    };
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::uint64_t bits = rng.NextU64();
        const int sx = std::clamp(x + offset(bits & 0xffffffffu), 0, w - 1);
        const int sy = std::clamp(y + offset(bits >> 32), 0, h - 1);
        z.at(x, y) = ideal.at(sx, sy);
      }
    }
  }
  Image<float> out = z;

  // 2. Stereo occlusion, sweeping each row from the right.
  if (c.stereo_occlusion) {
    for (int y = 0; y < h; ++y) {
      double min_right = 1e30;
      for (int x = w - 1; x >= 0; --x) {
        const float zz = z.at(x, y);
        if (zz <= 0.0f) continue;
        const double right = x - fb / zz;
        if (right < 0.0 || right >= min_right) out.at(x, y) = 0.0f;
        min_right = std::min(min_right, right);
      }
    }
  }

  // 3. Discontinuities and 4. thin structures, judged on the jittered depth.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (out.at(x, y) <= 0.0f) continue;
      const float zz = z.at(x, y);
      float far_neighbour = 0.0f;
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      bool border = false;
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < 0 || nx[k] >= w || ny[k] < 0 || ny[k] >= h) continue;
        const float zn = z.at(nx[k], ny[k]);
        if (zn <= 0.0f || std::abs(zn - zz) > c.edge_threshold * zz) {
          far_neighbour = std::max(far_neighbour, zn > 0.0f ? zn : zz);
        }
        if (have_ids && ids.at(nx[k], ny[k]) != ids.at(x, y)) border = true;
      }
      if (far_neighbour > 0.0f) {
        const double u = rng.Uniform();
        if (u < c.edge_holes) {
          out.at(x, y) = 0.0f;
          continue;
        }
        if (u < c.edge_holes + c.flying_pixels) {
          const double t = rng.Uniform(0.2, 0.8);
          out.at(x, y) = static_cast<float>(zz + t * (far_neighbour - zz));
        }
      }
      if (have_ids && IsThinClass(ids.at(x, y))) {
        const std::uint16_t id = ids.at(x, y);
        int run = 1;  // width of this region along the row, capped at 4
        for (int k = x - 1; k >= 0 && run < 4 && ids.at(k, y) == id; --k) ++run;
        for (int k = x + 1; k < w && run < 4 && ids.at(k, y) == id; ++k) ++run;
        if ((border || run <= 3) && rng.Bernoulli(c.thin_dropout)) out.at(x, y) = 0.0f;
      }
    }
  }

  // 5. Axial noise in disparity, 6. range limits.
  const double min_z = fb / c.disparity_search_px;
  for (float& zz : out.data) {
    if (zz <= 0.0f) continue;
    const double d = fb / zz + (c.subpixel > 0.0 ? rng.NormalZiggurat(0.0, c.subpixel) : 0.0);
    const double noisy = d > 0.0 ? fb / d : 0.0;
    zz = (noisy < min_z || noisy > c.max_range_m) ? 0.0f : static_cast<float>(noisy);
    // 8. Quantisation, here rather than last: the steps between only set pixels to 0.
    if (zz > 0.0f && c.quantisation_m > 0.0) zz = static_cast<float>(std::round(zz / c.quantisation_m) * c.quantisation_m);
  }

  // 7. Dropout patches (Poisson count by inversion) and sunlit pixels.
  const double mean = c.dropout_patches * (1.0 + 4.0 * c.sunlight);
  int patches = 0;
  for (double p = std::exp(-mean), cdf = p, u = rng.Uniform(); u > cdf && patches < 1000;) {
    ++patches;
    p *= mean / patches;
    cdf += p;
  }
  for (int k = 0; k < patches; ++k) {
    const double cx = rng.Uniform(0.0, w), cy = rng.Uniform(0.0, h);
    const double rx = rng.Uniform(2.0, 14.0), ry = rng.Uniform(2.0, 14.0);
    for (int y = std::max(0, int(cy - ry)); y < std::min(h, int(cy + ry) + 1); ++y) {
      for (int x = std::max(0, int(cx - rx)); x < std::min(w, int(cx + rx) + 1); ++x) {
        const double dx = (x - cx) / rx, dy = (y - cy) / ry;
        if (dx * dx + dy * dy <= 1.0) out.at(x, y) = 0.0f;
      }
    }
  }
  const bool have_rgb = frame.rgb.width == w && frame.rgb.height == h && frame.rgb.channels == 3;
  if (c.sunlight > 0.0 && have_rgb) {
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const double lum = (0.299 * frame.rgb.at(x, y, 0) + 0.587 * frame.rgb.at(x, y, 1) +
                            0.114 * frame.rgb.at(x, y, 2)) / 255.0;
        if (lum > 0.8 && rng.Bernoulli(0.6 * c.sunlight)) out.at(x, y) = 0.0f;
      }
    }
  }

  return out;
}

}  // namespace pomona
