#pragma once

// The memory one episode of a scenario needs at its peak, estimated before anything is built, so
// that a scenario too large for the machine is refused up front instead of failing hours in.
//
// The estimate counts what the episode would hold: the orchard's wood segments, fruit and leaves
// (each a physics body and a render mesh), the cameras' frames, the OctoMap's share of the wood's
// surface in range, A3N's nets when it perceives, and the libraries loaded. The counts come from generating the first trees of
// the orchard (all of it when small), scaled to the row; the cost of each item was measured
// (tools/bench/memory_estimate, docs/benchmarks.md#memory).

#include <cstdint>
#include <string>

#include "common/scenario.h"

namespace pomona {

struct MemoryEstimate {
  // What the episode holds.
  double wood_segments = 0.0;
  double fruit = 0.0;
  double leaves = 0.0;
  double pixels = 0.0;          // of the base and wrist cameras together
  double wood_area_m2 = 0.0;    // wood surface within the map's range of the shoulder
  // Their bytes.
  double libraries_bytes = 0.0;
  double wood_bytes = 0.0;
  double fruit_bytes = 0.0;
  double leaf_bytes = 0.0;
  double camera_bytes = 0.0;
  double map_bytes = 0.0;
  double perception_bytes = 0.0;  // A3N's nets

  double total_bytes() const;
  // "about 1.34 GiB (leaves 0.41, wood 0.37, fruit 0.19, cameras 0.01, map 0.06, perception 0.00,
  // libraries 0.29 GiB;
  // 214 k leaves, 30.5 k wood segments, 2.1 k fruit, 35 m^2 of wood in the map's range)".
  std::string Describe() const;
};

MemoryEstimate EstimateEpisodeMemory(const Scenario& s);

// "1.34 GiB".
std::string GiB(double bytes);

}  // namespace pomona
