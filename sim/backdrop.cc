#include "sim/backdrop.h"

#include <algorithm>
#include <cmath>

#include "common/rng.h"
#include "sim/orchard_generator.h"

namespace pomona {
namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;

void Append(TriangleMesh& to, const TriangleMesh& from, const Vector3d& shift) {
  const auto first = static_cast<std::uint32_t>(to.positions.size());
  for (const Vector3f& p : from.positions) to.positions.push_back(p + shift.cast<float>());
  to.normals.insert(to.normals.end(), from.normals.begin(), from.normals.end());
  to.colours.insert(to.colours.end(), from.colours.begin(), from.colours.end());
  for (std::uint32_t i : from.indices) to.indices.push_back(first + i);
}

// A wall of foliage facing the row at y = `y` from x0 to x1: rounded crowns 1.5 - 3.5 m wide
// whose tops stand 3 - 5 m high.
void AppendTreeLine(TriangleMesh& m, double y, double x0, double x1, Rng& rng) {
  const Vector3d n(0.0, y > 0.0 ? -1.0 : 1.0, 0.0);
  const double step = 0.25;
  double crown_x = x0, crown_w = 2.0, crown_h = 4.0;
  float shade = 1.0f;
  auto vertex = [&](double x, double z, float c) {
    m.positions.push_back(Vector3d(x, y, z).cast<float>());
    m.normals.push_back(n.cast<float>());
    m.colours.push_back(Vector3f(0.09f, 0.14f, 0.05f) * c);
  };
  for (double x = x0; x < x1; x += step) {
    if (x >= crown_x + crown_w) {
      crown_x = x;
      crown_w = rng.Uniform(1.5, 3.5);
      crown_h = rng.Uniform(3.0, 5.0);
      shade = static_cast<float>(rng.Uniform(0.6, 1.2));
    }
    auto top = [&](double at) {
      const double u = std::clamp((at - crown_x) / crown_w, 0.0, 1.0);
      return 0.55 * crown_h + 0.45 * crown_h * std::sqrt(std::sin(M_PI * u));
    };
    const auto first = static_cast<std::uint32_t>(m.positions.size());
    vertex(x, 0.0, 0.7f * shade);
    vertex(x + step, 0.0, 0.7f * shade);
    vertex(x + step, top(x + step), shade);
    vertex(x, top(x), shade);
    m.indices.insert(m.indices.end(), {first, first + 1, first + 2, first, first + 2, first + 3});
  }
}

}  // namespace

std::vector<Eigen::Vector4f> FoliageOf(const Orchard& o) {
  std::vector<Eigen::Vector4f> out;
  out.reserve(o.leaves.size());
  for (const Leaf& l : o.leaves) {
    const Vector3d c = l.X_WL.translation();
    out.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()),
                     static_cast<float>(kLeafBladeFill * l.length * l.width));
  }
  return out;
}

Backdrop BuildBackdrop(const Scenario& s, const Orchard& row, std::uint64_t seed) {
  Backdrop b;
  Rng rng(seed, "backdrop");
  double x_min = 0.0, x_max = 0.0;
  for (const Tree& t : row.trees) {
    x_min = std::min(x_min, t.base.x());
    x_max = std::max(x_max, t.base.x());
  }
  const double spacing = s.render.row_spacing_m;
  // Rows 4 m longer than the section at each end: a camera 1 m from the row, 69 deg wide, sees
  // the next row over about 6 m.
  OrchardConfig c = s.orchard;
  const int extra = static_cast<int>(std::ceil(4.0 / c.spacing_m));
  c.trees = std::min(200, static_cast<int>(std::lround((x_max - x_min) / c.spacing_m)) + 1 + 2 * extra);
  c.leaves.per_metre /= 3.0;
  const int fruit_per_tree = c.fruit.per_tree;
  c.fruit.per_tree = 0;  // hung below without the placement's checks, below
  c.leaves.length_m.lo *= 1.7;
  c.leaves.length_m.hi *= 1.7;
  const double row_x0 = x_min - extra * c.spacing_m;
  for (int k = 1; k <= s.render.neighbour_rows; ++k) {
    for (int side = -1; side <= 1; side += 2) {
      const Orchard o = GenerateOrchard(c, rng.NextU64());
      const Vector3d shift(row_x0 - o.trees.front().base.x(), side * k * spacing, 0.0);
      // Coarse tubes and spheres: a fruit 3.5 m away is about ten pixels across.
      TriangleMesh m;
      for (const Segment& seg : o.branches) AppendTube(m, seg, 5, kBarkColour);
      for (const Segment& seg : o.posts) AppendTube(m, seg, 6, kPostColour);
      for (const Segment& seg : o.wires) AppendTube(m, seg, 3, kWireColour);
      for (const Leaf& l : o.leaves) AppendLeaf(m, l);
      const int fruit = fruit_per_tree * static_cast<int>(o.trees.size());
      for (int i = 0; i < fruit && !o.branches.empty(); ++i) {
        const Segment& seg = o.branches[rng.UniformInt(0, static_cast<int>(o.branches.size()) - 1)];
        const double r = 0.5 * rng.Uniform(c.fruit.diameter_m.lo, c.fruit.diameter_m.hi);
        const Vector3d at = seg.p0 + rng.Uniform() * (seg.p1 - seg.p0) - Vector3d(0.0, 0.0, r + 0.02);
        if (at.z() < r) continue;
        const double u = rng.Uniform();
        const Vector3f skin = u < 0.6 ? Vector3f(0.55f, 0.06f, 0.05f)
                                      : u < 0.9 ? Vector3f(0.7f, 0.35f, 0.1f) : Vector3f(0.45f, 0.6f, 0.15f);
        AppendSphere(m, at, r, 3, skin * static_cast<float>(rng.Uniform(0.8, 1.1)));
      }
      Append(b.rows, m, shift);
      for (Eigen::Vector4f f : FoliageOf(o)) {
        f.head<3>() += shift.cast<float>();
        b.foliage.push_back(f);
      }
    }
  }
  const double far = (s.render.neighbour_rows + 1) * spacing;
  const double x0 = x_min - 25.0, x1 = x_max + 25.0;
  AppendTreeLine(b.rows, far, x0, x1, rng);
  AppendTreeLine(b.rows, -far, x0, x1, rng);
  // The ground out to the tree lines, just under the section's own.
  AppendBox(b.ground, Eigen::Isometry3d(Eigen::Translation3d(0.5 * (x0 + x1), 0.0, -0.012)),
            Vector3d(0.5 * (x1 - x0), far, 0.005), Vector3f(0.28f, 0.36f, 0.16f));
  return b;
}

}  // namespace pomona
