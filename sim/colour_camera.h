#pragma once

// A colour-sensor model after the Intel RealSense D435's RGB camera, applied to a linear-light
// render (all parts switchable through ColourSensorConfig, seeded). In order:
//  1. auto-exposure, average metering: the frame's mean Rec.709 luminance at base exposure is
//     brought to ae_target by the exposure time, then by analogue gain; past max_exposure_s x
//     max_gain the frame stays dark (dusk), and a bright sky in view darkens the rest;
//  2. grey-world white balance (per-channel gains, green 1) with strength awb_strength;
//  3. vignetting: a cos^4-shaped fall-off, 1 at the principal point, 1 - vignetting at the
//     farthest corner;
//  4. defocus: a thin-lens blur circle of radius defocus_px * |1/Z - 1/focus_m| px (capped at
//     8 px; the sky is at infinity), as a Gaussian of sigma radius / 2;
//  5. motion blur: a line kernel along the image velocity at the centre (from the angular
//     velocity and the linear velocity over the median depth) times the exposure time;
//  6. shot and read noise of the electrons collected, amplified by the analogue gain (the white
//     balance, a digital gain, scales it too);
//  7. clip to [0, 1], sRGB transfer curve, 8 bits;
//  8. JPEG compression at jpeg_quality (0: none).
// With config.enabled false the render is only clipped and sRGB-encoded (base exposure, gain 1).
// Sizes: linear w x h x 3, depth w x h x 1, k.width x k.height the same and k.fx, k.fy > 0; any
// other size, or a config with min_exposure_s > max_exposure_s, throws std::invalid_argument.
// The noise draws from one stream forked off `rng` (only when config.noise is on).

#include <Eigen/Core>
#include <cstdint>

#include "common/camera.h"
#include "common/image.h"
#include "common/rng.h"
#include "common/scenario.h"

namespace pomona {

// The camera's motion during the exposure, in its optical frame (x right, y down, z forward).
struct CameraMotion {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   // m/s
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();  // rad/s
};
struct ColourCapture {
  Image<std::uint8_t> rgb;       // 3 channels, sRGB
  double exposure_s = 0.0;       // what auto-exposure chose
  double gain = 1.0;
  Eigen::Vector3d white_balance = Eigen::Vector3d::Ones();  // per-channel gains applied
};
// `linear` is the render's linear RGB (3 channels, >= 0, may exceed 1: 1.0 is white at
// base_exposure_s and gain 1); `depth` metres along the optical axis, 0 where nothing (sky: at
// infinity). Same inputs and rng state: same image. Throws std::invalid_argument on size mismatch.
ColourCapture ApplyColourSensor(const Image<float>& linear, const Image<float>& depth, const CameraIntrinsics& k,
                                const ColourSensorConfig& config, const CameraMotion& motion, Rng& rng);

}  // namespace pomona
