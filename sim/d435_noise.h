#pragma once

// RealSense D435-style depth noise applied to an ideal depth render (all parts switchable through
// SensorConfig, seeded). The left imager is the reference; the right one sits `baseline_m` to its
// right. In order:
//  1. lateral jitter: each pixel takes the depth of a neighbour offset by N(0, lateral_px);
//  2. stereo occlusion: with disparity d = f B / Z a pixel maps to column x - d in the right image;
//     it has no depth when that falls outside the image (the band at the left edge, f B / Z px
//     wide) or when a nearer surface to its right maps over it (shadows left of foreground
//     objects);
//  3. depth discontinuities (relative jump > edge_threshold to a 4-neighbour): a hole with chance
//     edge_holes, else a flying pixel (a mix of both depths) with chance flying_pixels;
//  4. thin structures: pixels on the border of leaves, wood and wire regions, or in runs at most
//     3 px wide, lose their depth with chance thin_dropout;
//  5. axial noise: disparity + N(0, subpixel), so sigma_z = Z^2 subpixel / (f B);
//  6. range: no depth nearer than MinZ = f B / disparity_search_px or beyond max_range_m;
//  7. random dropout patches (Poisson, mean dropout_patches, more in sunlight) and, in sunlight,
//     dropouts on bright pixels;
//  8. quantisation to quantisation_m (1 mm).

#include <cstdint>

#include "common/rgbd_frame.h"
#include "common/rng.h"
#include "common/scenario.h"

namespace pomona {

// Returns the noisy depth for `frame` (ideal depth, colour and instance ids); with
// config.noise == false, the ideal depth unchanged. Same config, frame and rng state: same image.
Image<float> ApplyD435Noise(const RgbdFrame& frame, const SensorConfig& config, Rng& rng);

}  // namespace pomona
