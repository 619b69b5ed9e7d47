#pragma once

// Triangle meshes of orchard parts, shared by the mesh exporter and (later) the renderer.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "sim/orchard.h"

namespace pomona {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;  // metres, world frame
  std::vector<Eigen::Vector3f> normals;    // unit, per vertex
  std::vector<Eigen::Vector3f> colours;    // linear RGB in [0, 1], per vertex
  std::vector<std::uint32_t> indices;      // three per triangle, counter-clockwise from outside
  // Surface data per vertex, (u, v, material) with material a Surface: a leaf blade's
  // coordinates (u from -1 at the petiole to 1 at the tip, v from -1 to 1 across), zero for the
  // others. Shorter than positions where the last parts appended have none (kPlain).
  std::vector<Eigen::Vector3f> surface;
  size_t triangle_count() const { return indices.size() / 3; }
};

// What the field renderer draws a part as (its shading, beyond the vertex colour); its shader
// reads these numbers.
enum class Surface : int { kPlain = 0, kLeafBlade = 1, kSteel = 2, kTimber = 3 };
// Marks the vertices of `mesh` from `first` on as `material`.
void MarkSurface(TriangleMesh& mesh, std::uint32_t first, Surface material);

// A tapered tube from s.p0 to s.p1 with `sides` facets, closed by flat end caps.
void AppendTube(TriangleMesh& mesh, const Segment& s, int sides, const Eigen::Vector3f& colour);
// A UV sphere with `rings` latitude bands and 2 * rings longitude facets.
void AppendSphere(TriangleMesh& mesh, const Eigen::Vector3d& centre, double radius, int rings,
                  const Eigen::Vector3f& colour);
// A leaf blade: a flat six-sided outline (4 triangles) in the leaf frame's x-y plane, one sided;
// render it without culling. The outline covers kLeafBladeFill of length x width; its blade
// coordinates (surface) let the renderer cut the serrated margin and draw the veins.
constexpr double kLeafBladeFill = 0.6175;
void AppendLeaf(TriangleMesh& mesh, const Leaf& leaf);
// A box of half extents `half` at pose X_WB.
void AppendBox(TriangleMesh& mesh, const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& half,
               const Eigen::Vector3f& colour);

// The wood's and the trellis's colours (linear RGB), for every mesh of them.
inline const Eigen::Vector3f kBarkColour(0.32f, 0.22f, 0.14f);
inline const Eigen::Vector3f kWireColour(0.6f, 0.6f, 0.62f);
inline const Eigen::Vector3f kPostColour(0.45f, 0.36f, 0.25f);

// Named meshes of a whole orchard section: "wood", "leaves", "trellis", "fruit", "ground".
struct OrchardMeshes {
  TriangleMesh wood, leaves, trellis, fruit, ground;
};
// `fruit` includes each fruit's sphere and stem at its rest pose.
OrchardMeshes BuildOrchardMeshes(const Orchard& orchard);

}  // namespace pomona
