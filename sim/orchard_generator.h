#pragma once

#include "common/scenario.h"
#include "sim/orchard.h"

namespace pomona {

// Builds a seeded orchard section from its configuration. Architectures:
//  - tall_spindle: a central leader with short laterals spiralling around it (phyllotaxis),
//    longer near the ground, kept inside the canopy depth;
//  - planar_wall: a fruiting wall, laterals trained along the row, posts and wires in its plane;
//  - v_trellis: the planar wall with trees leaning alternately to either side, posts and wires
//    on both leaning planes.
// Fruit hang straight down from spurs on the wood; placement rejects any fruit that would touch
// wood, posts, wires or another fruit. Leaves never intersect a fruit. Same seed, same orchard.
Orchard GenerateOrchard(const OrchardConfig& config, std::uint64_t seed);

}  // namespace pomona
