#include "sim/mesh_builder.h"

#include <algorithm>
#include <cmath>

namespace pomona {
namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;

std::uint32_t AddVertex(TriangleMesh& m, const Vector3d& p, const Vector3d& n, const Vector3f& c) {
  m.positions.push_back(p.cast<float>());
  m.normals.push_back(n.normalized().cast<float>());
  m.colours.push_back(c);
  return static_cast<std::uint32_t>(m.positions.size() - 1);
}

void AddTriangle(TriangleMesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  m.indices.insert(m.indices.end(), {a, b, c});
}

Vector3d Perpendicular(const Vector3d& d) {
  const Vector3d helper = std::abs(d.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  return d.cross(helper).normalized();
}

}  // namespace

void AppendTube(TriangleMesh& m, const Segment& s, int sides, const Vector3f& colour) {
  const Vector3d axis = (s.p1 - s.p0).normalized();
  const Vector3d e1 = Perpendicular(axis);
  const Vector3d e2 = axis.cross(e1);
  const std::uint32_t first = static_cast<std::uint32_t>(m.positions.size());
  for (int k = 0; k < sides; ++k) {
    const double a = 2.0 * M_PI * k / sides;
    const Vector3d radial = std::cos(a) * e1 + std::sin(a) * e2;
    AddVertex(m, s.p0 + s.r0 * radial, radial, colour);
    AddVertex(m, s.p1 + s.r1 * radial, radial, colour);
  }
  for (int k = 0; k < sides; ++k) {
    const std::uint32_t a0 = first + 2 * k, a1 = a0 + 1;
    const std::uint32_t b0 = first + 2 * ((k + 1) % sides), b1 = b0 + 1;
    AddTriangle(m, a0, b0, b1);
    AddTriangle(m, a0, b1, a1);
  }
  // End caps as fans around a centre vertex.
  for (int end = 0; end < 2; ++end) {
    const Vector3d& c = end == 0 ? s.p0 : s.p1;
    const double r = end == 0 ? s.r0 : s.r1;
    const Vector3d n = end == 0 ? -axis : axis;
    const std::uint32_t centre = AddVertex(m, c, n, colour);
    const std::uint32_t ring = static_cast<std::uint32_t>(m.positions.size());
    for (int k = 0; k < sides; ++k) {
      const double a = 2.0 * M_PI * k / sides;
      AddVertex(m, c + r * (std::cos(a) * e1 + std::sin(a) * e2), n, colour);
    }
    for (int k = 0; k < sides; ++k) {
      const std::uint32_t p = ring + k, q = ring + (k + 1) % sides;
      if (end == 0) AddTriangle(m, centre, q, p);
      else AddTriangle(m, centre, p, q);
    }
  }
}

void AppendSphere(TriangleMesh& m, const Vector3d& centre, double radius, int rings,
                  const Vector3f& colour) {
  const int segs = 2 * rings;
  const std::uint32_t first = static_cast<std::uint32_t>(m.positions.size());
  for (int i = 0; i <= rings; ++i) {
    const double theta = M_PI * i / rings;
    for (int j = 0; j <= segs; ++j) {
      const double phi = 2.0 * M_PI * j / segs;
      const Vector3d n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                       std::cos(theta));
      AddVertex(m, centre + radius * n, n, colour);
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segs; ++j) {
      const std::uint32_t a = first + i * (segs + 1) + j, b = a + segs + 1;
      if (i > 0) AddTriangle(m, a, b, a + 1);
      if (i + 1 < rings) AddTriangle(m, a + 1, b, b + 1);
    }
  }
}

void AppendLeaf(TriangleMesh& m, const Leaf& leaf) {
  const double h = 0.5 * leaf.length, w = 0.5 * leaf.width;
  // Outline: petiole end, two shoulders each side, tip (the renderer's field_leaf cuts the
  // serrated margin from this outline's half-width).
  const Vector3d local[6] = {{-h, 0, 0}, {-0.4 * h, w, 0}, {0.35 * h, 0.8 * w, 0},
                             {h, 0, 0},  {0.35 * h, -0.8 * w, 0}, {-0.4 * h, -w, 0}};
  const Vector3d n = leaf.X_WL.linear().col(2);
  const std::uint32_t first = static_cast<std::uint32_t>(m.positions.size());
  m.surface.resize(first, Vector3f::Zero());
  for (const Vector3d& p : local) {
    AddVertex(m, leaf.X_WL * p, n, leaf.colour);
    m.surface.emplace_back(static_cast<float>(p.x() / h), static_cast<float>(p.y() / w),
                           static_cast<float>(Surface::kLeafBlade));
  }
  AddTriangle(m, first, first + 1, first + 5);
  AddTriangle(m, first + 1, first + 2, first + 5);
  AddTriangle(m, first + 2, first + 4, first + 5);
  AddTriangle(m, first + 2, first + 3, first + 4);
}

void MarkSurface(TriangleMesh& m, std::uint32_t first, Surface material) {
  m.surface.resize(first, Vector3f::Zero());
  m.surface.resize(m.positions.size(), Vector3f(0.0f, 0.0f, static_cast<float>(material)));
}

void AppendBox(TriangleMesh& m, const Eigen::Isometry3d& X_WB, const Vector3d& half,
               const Vector3f& colour) {
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      Vector3d n = Vector3d::Zero();
      n[axis] = sign;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      std::uint32_t idx[4];
      const double su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        Vector3d p = Vector3d::Zero();
        p[axis] = sign * half[axis];
        p[u] = su[k] * half[u];
        p[v] = sv[k] * half[v];
        idx[k] = AddVertex(m, X_WB * p, X_WB.linear() * n, colour);
      }
      if (sign > 0) {
        AddTriangle(m, idx[0], idx[1], idx[2]);
        AddTriangle(m, idx[0], idx[2], idx[3]);
      } else {
        AddTriangle(m, idx[0], idx[2], idx[1]);
        AddTriangle(m, idx[0], idx[3], idx[2]);
      }
    }
  }
}

OrchardMeshes BuildOrchardMeshes(const Orchard& o) {
  OrchardMeshes out;
  for (const Segment& s : o.branches) {
    AppendTube(out.wood, s, s.max_radius() > 0.01 ? 10 : 6, kBarkColour);
  }
  for (const Segment& s : o.posts) AppendTube(out.trellis, s, 12, kPostColour);
  MarkSurface(out.trellis, 0, Surface::kTimber);
  const auto wires = static_cast<std::uint32_t>(out.trellis.positions.size());
  for (const Segment& s : o.wires) AppendTube(out.trellis, s, 4, kWireColour);
  MarkSurface(out.trellis, wires, Surface::kSteel);
  for (const Leaf& l : o.leaves) AppendLeaf(out.leaves, l);
  for (const Fruit& f : o.fruits) {
    AppendSphere(out.fruit, f.centre, f.radius, 8, f.colour);
    // The stem as a thin tube from the anchor to the fruit top.
    const Segment stem{f.stem_anchor, f.centre + Vector3d(0, 0, f.radius * 0.9),
                       0.5 * f.stem_diameter, 0.5 * f.stem_diameter, f.tree};
    AppendTube(out.fruit, stem, 4, Vector3f(0.35f, 0.3f, 0.12f));
  }
  // Ground: a rectangle under the section with a margin.
  double x0 = -1.0, x1 = 1.0;
  for (const Tree& t : o.trees) {
    x0 = std::min(x0, t.base.x() - 1.5);
    x1 = std::max(x1, t.base.x() + 1.5);
  }
  AppendBox(out.ground, Eigen::Isometry3d(Eigen::Translation3d(0.5 * (x0 + x1), 0.0, -0.005)),
            Vector3d(0.5 * (x1 - x0), 2.0, 0.005), Vector3f(0.28f, 0.36f, 0.16f));
  return out;
}

}  // namespace pomona
