#include "sim/memory_estimate.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/orchard_generator.h"

namespace pomona {
namespace {

// Trees generated to count what a tree holds: enough to average over, cheap at any size.
constexpr int kSampleTrees = 3;

// Bytes per item at an episode's peak (resident set), measured on Debian 12 with Mesa's llvmpipe
// by tools/bench/memory_estimate from quickstart variants; docs/benchmarks.md#memory gives the
// fit and the held-out check. Each item is a physics body and a render mesh: a fruit's sphere
// mesh is the largest.
constexpr double kLibrariesBytes = 316e6;  // the process with its libraries, an empty scene
constexpr double kWoodSegmentBytes = 12.7e3;
constexpr double kFruitBytes = 95e3;
constexpr double kLeafBytes = 1.1e3;     // a box in its cell's compound and its render mesh
constexpr double kPixelBytes = 15.8;         // the frames and buffers of a rendered, noised view
constexpr double kMapBytesPerCell = 1070.0;  // OctoMap, per wood surface cell (area / resolution^2)
constexpr double kA3nBytes = 108e6;          // A3N's two nets and their activations

double WoodArea(const Segment& s) { return M_PI * (s.r0 + s.r1) * s.length(); }

std::string Count(double n) {
  char text[32];
  if (n >= 1e6) {
    std::snprintf(text, sizeof text, "%.1f M", n / 1e6);
  } else if (n >= 1e3) {
    std::snprintf(text, sizeof text, "%.1f k", n / 1e3);
  } else {
    std::snprintf(text, sizeof text, "%.0f", n);
  }
  return text;
}

}  // namespace

double MemoryEstimate::total_bytes() const {
  return libraries_bytes + perception_bytes + wood_bytes + fruit_bytes + leaf_bytes + camera_bytes + map_bytes;
}

std::string GiB(double bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return text;
}

std::string MemoryEstimate::Describe() const {
  const double g = 1024.0 * 1024.0 * 1024.0;
  char text[320];
  std::snprintf(text, sizeof text,
                "about %s (leaves %.2f, wood %.2f, fruit %.2f, cameras %.2f, map %.2f, perception %.2f, libraries %.2f GiB; "
                "%s leaves, %s wood segments, %s fruit, %.0f m^2 of wood in the map's range)",
                GiB(total_bytes()).c_str(), leaf_bytes / g, wood_bytes / g, fruit_bytes / g, camera_bytes / g,
                map_bytes / g, perception_bytes / g, libraries_bytes / g, Count(leaves).c_str(), Count(wood_segments).c_str(),
                Count(fruit).c_str(), wood_area_m2);
  return text;
}

MemoryEstimate EstimateEpisodeMemory(const Scenario& s) {
  OrchardConfig sample_config = s.orchard;
  sample_config.trees = std::min(s.orchard.trees, kSampleTrees);
  // The sample's own shortfall warnings would only repeat, or mislead about, the episode's.
  const spdlog::level::level_enum level = spdlog::get_level();
  spdlog::set_level(spdlog::level::err);
  const Orchard sample = GenerateOrchard(sample_config, s.seed);
  spdlog::set_level(level);

  const double per_tree = 1.0 / sample_config.trees;
  const double trees = s.orchard.trees;
  MemoryEstimate e;
  e.wood_segments = trees * per_tree * static_cast<double>(sample.branches.size() + sample.posts.size() + sample.wires.size());
  e.fruit = trees * per_tree * static_cast<double>(sample.fruits.size());
  e.leaves = trees * per_tree * static_cast<double>(sample.leaves.size());
  e.pixels = static_cast<double>(s.cameras.base.width) * s.cameras.base.height +
             static_cast<double>(s.cameras.wrist.width) * s.cameras.wrist.height;
  // The map holds the wood within its range of the cameras, which work round the shoulder: the
  // trees that range spans, at the sample's wood per tree.
  double wood_area = 0.0;
  for (const Segment& seg : sample.branches) wood_area += WoodArea(seg);
  const double trees_in_range = std::min(trees, 1.0 + 2.0 * std::floor(s.map.max_range_m / s.orchard.spacing_m));
  e.wood_area_m2 = trees_in_range * per_tree * wood_area;

  e.libraries_bytes = kLibrariesBytes;
  e.perception_bytes = s.perception.kind == PerceptionKind::kA3n ? kA3nBytes : 0.0;
  e.wood_bytes = kWoodSegmentBytes * e.wood_segments;
  e.fruit_bytes = kFruitBytes * e.fruit;
  e.leaf_bytes = kLeafBytes * e.leaves;
  e.camera_bytes = kPixelBytes * e.pixels;
  e.map_bytes = kMapBytesPerCell * e.wood_area_m2 / (s.map.resolution * s.map.resolution);
  return e;
}

}  // namespace pomona
