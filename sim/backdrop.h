#pragma once

// What a field photograph shows around the simulated row, drawn but never simulated (no
// colliders, no labels): the neighbouring rows at
// render.row_spacing_m on both sides (the same architecture on other seeds, longer than the
// section so that no row ends in view), a tree line beyond the last of them and a ground that
// reaches it. The neighbouring rows carry a third of the section's leaves at 1.7 times the
// length, the same leaf area in fewer triangles: at 3 m and more a leaf is a few pixels.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "common/scenario.h"
#include "sim/mesh_builder.h"
#include "sim/orchard.h"

namespace pomona {

struct Backdrop {
  TriangleMesh rows;    // the neighbouring rows and tree lines (instance::kBackdrop), world frame
  TriangleMesh ground;  // out to the tree lines (instance::kGround)
  // Foliage for the canopy's ambient occlusion: leaf centre (x, y, z) and one-sided area (m^2).
  std::vector<Eigen::Vector4f> foliage;
};

// The backdrop of `row` (the simulated section) for the scenario's render keys; `seed` picks the
// neighbouring rows' trees. Same inputs, same backdrop.
Backdrop BuildBackdrop(const Scenario& scenario, const Orchard& row, std::uint64_t seed);

// Leaf centres and areas of an orchard section, as Backdrop::foliage holds them.
std::vector<Eigen::Vector4f> FoliageOf(const Orchard& orchard);

}  // namespace pomona
