#pragma once

// PNG files of RGB-D frames, written atomically. depth: 16-bit millimetres, 0 = no depth;
// instances: 16-bit ids (common/rgbd_frame.h).

#include <cstdint>
#include <string>

#include "common/image.h"
#include "common/rgbd_frame.h"

namespace pomona {

std::string EncodePng(const Image<std::uint8_t>& rgb);
std::string EncodeDepthPng(const Image<float>& depth_m);
std::string EncodePng16(const Image<std::uint16_t>& image);
void WriteRgbPng(const std::string& path, const Image<std::uint8_t>& rgb);
void WriteDepthPng(const std::string& path, const Image<float>& depth_m);
void WritePng16(const std::string& path, const Image<std::uint16_t>& image);
// Reads a 16-bit PNG (depth in mm or instance ids); throws std::runtime_error naming the path.
Image<std::uint16_t> ReadPng16(const std::string& path);
// Reads an 8-bit colour PNG as RGB; throws std::runtime_error naming the path.
Image<std::uint8_t> ReadRgbPng(const std::string& path);

// For a person: the colour image with every fruit's mask tinted and outlined, beside the depth
// colourised (near = warm, far = cool, no depth = black), one PNG.
Image<std::uint8_t> MakeOverlay(const RgbdFrame& frame, const Image<float>& depth_m);
// Colour, depth and masks side by side, as in docs/render_wrist.png.
Image<std::uint8_t> MakeTriptych(const RgbdFrame& frame, const Image<float>& depth_m);

}  // namespace pomona
