#pragma once

// COCO run-length encoding of binary masks: runs over the pixels in column-major order (down the
// first column, then the next), alternating 0s and 1s and starting with a run of 0s; "counts" as
// COCO's compressed string (each run, after the first two, stored as the difference to the run
// two before it, in 5-bit groups with a continuation bit, offset by 48 into printable ASCII).

#include <cstdint>
#include <string>
#include <vector>

namespace pomona {

// Runs of `mask` (row-major, width x height, nonzero = inside).
std::vector<std::uint32_t> RleRuns(const std::vector<std::uint8_t>& mask, int width, int height);
// The same runs for the pixels of `labels` (row-major, width x height) equal to `id`, all of
// which lie in the box x0..x1, y0..y1: only the box is read.
std::vector<std::uint32_t> RleRunsOf(const std::vector<std::uint16_t>& labels, int width, int height, std::uint16_t id,
                                     int x0, int y0, int x1, int y1);
std::string RleToString(const std::vector<std::uint32_t>& runs);
// Throws std::invalid_argument on a malformed string.
std::vector<std::uint32_t> RleFromString(const std::string& counts);
// Row-major mask (0 / 1) from runs; throws std::invalid_argument if the runs do not add up or
// the size is negative.
std::vector<std::uint8_t> RleDecode(const std::vector<std::uint32_t>& runs, int width, int height);

}  // namespace pomona
