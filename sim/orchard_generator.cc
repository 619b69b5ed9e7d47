#include "sim/orchard_generator.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "common/rng.h"
#include "sim/grid.h"
#include "sim/mesh_builder.h"

namespace pomona {
namespace {

using Eigen::Vector3d;

constexpr double kDeg = M_PI / 180.0;
constexpr double kGroundClearance = 0.3;  // lowest fruit bottom above the ground
constexpr double kSpurRadius = 0.004;
constexpr int kFruitAttempts = 60;

Vector3d AnyPerpendicular(const Vector3d& d) {
  const Vector3d helper = std::abs(d.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  return d.cross(helper).normalized();
}

// Tilts direction d by a normally distributed angle (sigma in degrees) about a random axis
// perpendicular to it.
Vector3d Perturb(const Vector3d& d, double sigma_deg, Rng& rng) {
  const Vector3d axis =
      Eigen::AngleAxisd(rng.Uniform(0.0, 2.0 * M_PI), d) * AnyPerpendicular(d);
  return (Eigen::AngleAxisd(rng.Normal(0.0, sigma_deg * kDeg), axis) * d).normalized();
}

// Rounding slack of the grid's query boxes.
constexpr double kGridSlack = 1e-6;

// A branch (leader or lateral) as a run of consecutive segments in Orchard::branches.
struct Limb {
  int first = 0;
  int count = 0;
  double length = 0.0;
  bool leader = false;
  int tree = 0;
};

// Point and radius at arc length s along a limb.
struct AxisPoint {
  Vector3d p;
  Vector3d dir;
  double radius;
};

class Generator {
 public:
  Generator(const OrchardConfig& c, std::uint64_t seed)
      : c_(c),
        wood_rng_(seed, "orchard.wood"),
        fruit_rng_(seed, "orchard.fruit"),
        leaf_rng_(seed, "orchard.leaves") {
    o_.seed = seed;
    o_.architecture = c.architecture;
  }

  Orchard Run() {
    const bool walled = c_.architecture != "tall_spindle";
    for (int i = 0; i < c_.trees; ++i) GrowTree(i);
    if (walled) BuildTrellis();
    for (int k = 0; k < static_cast<int>(o_.branches.size()); ++k) IndexWood(kBranch, k);
    for (int k = 0; k < static_cast<int>(o_.posts.size()); ++k) IndexWood(kPost, k);
    for (int k = 0; k < static_cast<int>(o_.wires.size()); ++k) IndexWood(kWire, k);
    o_.fruits_requested = c_.fruit.per_tree * c_.trees;
    for (int i = 0; i < c_.trees; ++i) PlaceFruit(i);
    leaves_per_metre_ = LeavesPerMetre(c_.leaves.area_per_metre_m2);
    for (const Limb& limb : limbs_) GrowLeaves(limb);
    // A leaf area target: more passes for what the first fell short by (the leaves a fruit
    // refused), until within 2 %.
    const double target = c_.leaves.area_per_metre_m2;
    for (int pass = 0; target > 0.0 && pass < 4; ++pass) {
      double area = 0.0;
      for (const Leaf& l : o_.leaves) area += kLeafBladeFill * l.length * l.width;
      const double missing = target - area / (c_.trees * c_.spacing_m);
      if (missing < 0.02 * target) break;
      leaves_per_metre_ = LeavesPerMetre(missing);
      for (const Limb& limb : limbs_) GrowLeaves(limb);
    }
    if (static_cast<int>(o_.fruits.size()) < o_.fruits_requested) {
      spdlog::warn("orchard: placed {} of {} fruit (no free spot for the rest)", o_.fruits.size(),
                   o_.fruits_requested);
    }
    return std::move(o_);
  }

 private:
  double TreeX(int i) const { return (i - 0.5 * (c_.trees - 1)) * c_.spacing_m; }
  bool Walled() const { return c_.architecture != "tall_spindle"; }
  // v_trellis trees lean alternately away from (-y, even) and towards (+y, odd) the robot side.
  Vector3d LeaderDirection(int tree) const {
    if (c_.architecture != "v_trellis") return Vector3d::UnitZ();
    const double a = c_.trellis.v_angle_deg * kDeg;
    return Vector3d(0.0, (tree % 2 == 0 ? -1.0 : 1.0) * std::sin(a), std::cos(a));
  }

  // Grows a polyline limb from `start` along `dir`; `steer(k, dir)` returns the next direction.
  template <class Steer>
  Limb Grow(int tree, bool leader, const Vector3d& start, Vector3d dir, double length, double r0,
            double r1, Steer steer) {
    Limb limb{static_cast<int>(o_.branches.size()), 0, length, leader, tree};
    const int n = std::max(1, static_cast<int>(std::ceil(length / c_.tree.segment_length_m)));
    Vector3d p = start;
    for (int k = 0; k < n; ++k) {
      const double step = length / n;
      Segment s;
      s.p0 = p;
      s.p1 = p + dir * step;
      s.r0 = r0 + (r1 - r0) * k / n;
      s.r1 = r0 + (r1 - r0) * (k + 1) / n;
      s.tree = tree;
      o_.branches.push_back(s);
      p = s.p1;
      dir = steer(k, dir);
    }
    limb.count = n;
    return limb;
  }

  AxisPoint At(const Limb& limb, double s) const {
    double acc = 0.0;
    for (int k = 0; k < limb.count; ++k) {
      const Segment& seg = o_.branches[limb.first + k];
      const double len = seg.length();
      if (s <= acc + len || k + 1 == limb.count) {
        const double t = std::clamp((s - acc) / len, 0.0, 1.0);
        return {seg.p0 + t * (seg.p1 - seg.p0), (seg.p1 - seg.p0) / len,
                seg.r0 + t * (seg.r1 - seg.r0)};
      }
      acc += len;
    }
    return {o_.branches[limb.first].p0, Vector3d::UnitZ(), o_.branches[limb.first].r0};
  }

  void GrowTree(int i) {
    const TreeConfig& t = c_.tree;
    Rng& rng = wood_rng_;
    Tree tree{i, Vector3d(TreeX(i), 0.0, 0.0), rng.Uniform(t.height_m.lo, t.height_m.hi)};
    o_.trees.push_back(tree);

    // The leader wanders a little but is pulled back to its training direction.
    const Vector3d target = LeaderDirection(i);
    const double leader_len = tree.height / target.z();
    const Limb leader = Grow(i, true, tree.base, target, leader_len, t.trunk_radius_m,
                             t.tip_radius_m, [&](int, const Vector3d& d) {
                               return (Perturb(d, t.crookedness_deg, rng) + 0.5 * target)
                                   .normalized();
                             });
    limbs_.push_back(leader);

    const int n = rng.UniformInt(t.laterals_min, t.laterals_max);
    const double lo = t.first_lateral_height_m;
    const double hi = std::max(lo + 0.1, tree.height - 0.25);
    const double az0 = rng.Uniform(0.0, 2.0 * M_PI);
    for (int k = 0; k < n; ++k) {
      const double frac = (k + rng.Uniform(0.2, 0.8)) / n;  // stratified heights
      const AxisPoint base = At(leader, (lo + frac * (hi - lo)) / target.z());
      double az;
      if (Walled()) {
        az = (k % 2 == 0 ? 0.0 : M_PI) + rng.Normal(0.0, 12.0 * kDeg);
      } else {
        az = az0 + k * 137.5 * kDeg + rng.Normal(0.0, 10.0 * kDeg);  // phyllotaxis spiral
      }
      const double pitch = rng.Uniform(t.lateral_droop_deg.lo, t.lateral_droop_deg.hi) * kDeg;
      // Spindle laterals shorten towards the top (conical canopy).
      double length = rng.Uniform(t.lateral_length_m.lo, t.lateral_length_m.hi);
      if (!Walled()) length *= 1.0 - 0.5 * frac;
      const double across = std::abs(std::sin(az) * std::cos(pitch));
      const double half_depth = 0.5 * c_.canopy_depth_m - 0.05;
      if (across * length > half_depth) length = half_depth / std::max(across, 1e-6);
      length = std::max(length, t.segment_length_m);
      const Vector3d dir(std::cos(pitch) * std::cos(az), std::cos(pitch) * std::sin(az),
                         -std::sin(pitch));
      const double r0 = t.lateral_radius_ratio * base.radius;
      limbs_.push_back(Grow(i, false, base.p, dir, length, r0, r0 * t.lateral_taper,
                            [&](int, const Vector3d& d) {
                              // Sag a few degrees per segment, plus a small random bend.
                              Vector3d next = Perturb(d, 0.5 * t.crookedness_deg, rng);
                              next.z() -= std::sin(4.0 * kDeg);
                              return next.normalized();
                            }));
    }
  }

  void BuildTrellis() {
    const TrellisConfig& t = c_.trellis;
    const double x0 = TreeX(0) - 0.5 * c_.spacing_m;
    const double x1 = TreeX(c_.trees - 1) + 0.5 * c_.spacing_m;
    const int n_posts = std::max(2, 1 + static_cast<int>(std::ceil((x1 - x0) / t.post_spacing_m)));
    const bool v = c_.architecture == "v_trellis";
    const double lean = v ? std::tan(t.v_angle_deg * kDeg) : 0.0;
    const std::vector<double> sides = v ? std::vector<double>{-1.0, 1.0} : std::vector<double>{0.0};
    for (double side : sides) {
      for (int k = 0; k < n_posts; ++k) {
        const double x = x0 + (x1 - x0) * k / (n_posts - 1);
        o_.posts.push_back({Vector3d(x, 0.0, 0.0),
                            Vector3d(x, side * lean * t.post_height_m, t.post_height_m),
                            t.post_radius_m, t.post_radius_m, -1});
      }
      for (double h : t.wire_heights_m) {
        if (h > t.post_height_m) continue;
        const double y = side * lean * h;
        o_.wires.push_back({Vector3d(x0, y, h), Vector3d(x1, y, h), t.wire_radius_m,
                            t.wire_radius_m, -1});
      }
    }
  }

  // Wood in the grid: ids are kWoodLists x index + list.
  enum WoodList { kBranch, kPost, kWire, kWoodLists };
  const Segment& Wood(int id) const {
    const std::vector<Segment>* lists[] = {&o_.branches, &o_.posts, &o_.wires};
    return (*lists[id % kWoodLists])[id / kWoodLists];
  }
  void IndexWood(WoodList list, int index) {
    const Segment& s = Wood(index * kWoodLists + list);
    const Vector3d r = Vector3d::Constant(s.max_radius());
    wood_grid_.Insert(index * kWoodLists + list, s.p0.cwiseMin(s.p1) - r, s.p0.cwiseMax(s.p1) + r);
  }

  // True when a sphere keeps `gap` from every wood, post, wire segment and every fruit.
  bool SphereIsFree(const Vector3d& c, double r, double gap) const {
    const Vector3d lo = c - Vector3d::Constant(r + gap + kGridSlack);
    const Vector3d hi = c + Vector3d::Constant(r + gap + kGridSlack);
    if (wood_grid_.Any(lo, hi, [&](int id) { return SphereCapsuleGap(c, r, Wood(id)) < gap; })) return false;
    return !fruit_grid_.Any(lo, hi, [&](int i) {
      const Fruit& f = o_.fruits[i];
      return (f.centre - c).norm() - f.radius - r < gap;
    });
  }

  // True when the stem (anchor straight down to the fruit top) crosses no branch in the grid (its
  // own spur is not yet there).
  bool StemIsFree(const Vector3d& anchor, const Vector3d& top) const {
    constexpr double kStemRadius = 0.0015;
    const Vector3d slack = Vector3d::Constant(kStemRadius + kGridSlack);
    return !wood_grid_.Any(anchor.cwiseMin(top) - slack, anchor.cwiseMax(top) + slack, [&](int id) {
      if (id % kWoodLists != kBranch) return false;
      const Segment& s = Wood(id);
      // Sample the stem; it is short, so a few points bound the gap closely.
      for (int k = 0; k <= 4; ++k) {
        const Vector3d p = anchor + (top - anchor) * (k / 4.0);
        if (DistanceToAxis(s, p) < s.max_radius() + kStemRadius) return true;
      }
      return false;
    });
  }

  void PlaceFruit(int tree) {
    const FruitConfig& fc = c_.fruit;
    const StemConfig& sc = c_.stem;
    Rng& rng = fruit_rng_;
    // Fruit-bearing limbs of this tree, weighted by length (the leader's upper part counts less).
    std::vector<const Limb*> limbs;
    std::vector<double> weights;
    double total = 0.0;
    for (const Limb& l : limbs_) {
      if (l.tree != tree) continue;
      limbs.push_back(&l);
      weights.push_back(l.leader ? 0.25 * l.length : l.length);
      total += weights.back();
    }
    if (total <= 0.0) return;
    const double colour_total = fc.red + fc.bicolour + fc.green;

    const Limb* prev_limb = nullptr;
    double prev_s = 0.0;
    int cluster = 0;
    for (int n = 0; n < fc.per_tree; ++n) {
      const double radius = 0.5 * rng.Uniform(fc.diameter_m.lo, fc.diameter_m.hi);
      const double stem_len = rng.Uniform(sc.length_m.lo, sc.length_m.hi);
      const bool join = prev_limb && cluster < fc.max_cluster && rng.Bernoulli(fc.clustering);
      bool placed = false;
      for (int attempt = 0; attempt < kFruitAttempts && !placed; ++attempt) {
        const Limb* limb;
        double s;
        if (join && attempt < kFruitAttempts / 2) {
          limb = prev_limb;  // a cluster: a neighbouring spur on the same limb
          const double side = rng.Bernoulli(0.5) ? 1.0 : -1.0;
          s = prev_s + side * rng.Uniform(2.0, 3.2) * radius;
          if (s < 0.0 || s > limb->length) continue;
        } else {
          double pick = rng.Uniform(0.0, total);
          size_t k = 0;
          while (k + 1 < weights.size() && pick > weights[k]) pick -= weights[k++];
          limb = limbs[k];
          const double s_min = limb->leader ? c_.tree.first_lateral_height_m : 0.15 * limb->length;
          s = rng.Uniform(s_min, limb->length);
        }
        const AxisPoint a = At(*limb, s);
        // Spur: a short piece of wood pointing sideways or down from the branch surface.
        const Vector3d e1 = AnyPerpendicular(a.dir);
        const Vector3d e2 = a.dir.cross(e1);
        const double phi = rng.Uniform(0.0, 2.0 * M_PI);
        const Vector3d out = std::cos(phi) * e1 + std::sin(phi) * e2;
        if (out.z() > 0.3) continue;
        const double spur_len = rng.Uniform(0.008, 0.025);
        const Vector3d anchor = a.p + out * (a.radius + spur_len);
        const Vector3d centre = anchor - Vector3d::UnitZ() * (stem_len + radius);
        if (centre.z() - radius < kGroundClearance) continue;
        if (!SphereIsFree(centre, radius, fc.clearance_m)) continue;
        const Segment spur{a.p + out * (0.5 * a.radius), anchor, kSpurRadius, 0.75 * kSpurRadius,
                           tree};
        // The stem clears all other wood, and the fruit its own spur too.
        if (!StemIsFree(anchor, anchor - Vector3d::UnitZ() * stem_len) ||
            SphereCapsuleGap(centre, radius, spur) < fc.clearance_m) {
          continue;
        }
        o_.branches.push_back(spur);
        IndexWood(kBranch, static_cast<int>(o_.branches.size()) - 1);
        Fruit f;
        f.id = static_cast<int>(o_.fruits.size()) + 1;
        f.tree = tree;
        f.centre = centre;
        f.radius = radius;
        f.mass = fc.density_kg_m3 * 4.0 / 3.0 * M_PI * radius * radius * radius;
        f.stem_anchor = anchor;
        f.stem_length = stem_len;
        f.stem_diameter = rng.Uniform(sc.diameter_m.lo, sc.diameter_m.hi);
        f.pull_threshold_n = rng.Uniform(sc.pull_threshold_n.lo, sc.pull_threshold_n.hi);
        f.twist_threshold_nm = rng.Uniform(sc.twist_threshold_nm.lo, sc.twist_threshold_nm.hi);
        f.bend_threshold_nm = rng.Uniform(sc.bend_threshold_nm.lo, sc.bend_threshold_nm.hi);
        f.bend_limit_rad = sc.bend_limit_deg * M_PI / 180.0;
        f.bend_stiffness_nm_per_rad = sc.bend_stiffness_nm_per_rad;
        f.twist_stiffness_nm_per_rad = sc.twist_stiffness_nm_per_rad;
        f.colour_class = PickColour(rng.Uniform(0.0, colour_total));
        f.colour = SkinColour(f.colour_class, rng);
        o_.fruits.push_back(f);
        fruit_grid_.Insert(static_cast<int>(o_.fruits.size()) - 1, centre - Vector3d::Constant(radius),
                           centre + Vector3d::Constant(radius));
        cluster = (join && limb == prev_limb) ? cluster + 1 : 1;
        prev_limb = limb;
        prev_s = s;
        placed = true;
      }
    }
  }

  FruitColour PickColour(double u) const {
    if (u < c_.fruit.red) return FruitColour::kRed;
    if (u < c_.fruit.red + c_.fruit.bicolour) return FruitColour::kBicolour;
    return FruitColour::kGreen;
  }

  static Eigen::Vector3f SkinColour(FruitColour c, Rng& rng) {
    Eigen::Vector3d base;
    switch (c) {
      case FruitColour::kRed:
        base = {0.62, 0.07, 0.06};
        break;
      case FruitColour::kBicolour:
        base = {0.72, 0.32, 0.10};
        break;
      case FruitColour::kGreen:
        base = {0.45, 0.62, 0.14};
        break;
    }
    // Relative jitter: an absolute one would swamp the small channels once gamma-encoded.
    for (int k = 0; k < 3; ++k) base[k] = std::clamp(base[k] * (1.0 + rng.Normal(0.0, 0.12)), 0.0, 1.0);
    return base.cast<float>();
  }

  // True when a leaf box keeps a small gap from every fruit.
  bool LeafIsFree(const Eigen::Isometry3d& X_WL, const Eigen::Vector3d& half) const {
    constexpr double kGap = 0.002;
    const double reach = half.norm() + kGap;
    const Vector3d& centre = X_WL.translation();
    const Vector3d slack = Vector3d::Constant(reach + kGridSlack);
    return !fruit_grid_.Any(centre - slack, centre + slack, [&](int i) {
      const Fruit& f = o_.fruits[i];
      if ((f.centre - centre).norm() > reach + f.radius) return false;
      const Vector3d p = X_WL.inverse() * f.centre;  // fruit centre in the leaf frame
      const Vector3d closest = p.cwiseMax(-half).cwiseMin(half);
      return (p - closest).norm() < f.radius + kGap;
    });
  }

  // Leaves on the canopy's wood (the segments GrowLeaves uses).
  bool Leafy(const Limb& limb, const Segment& seg) const {
    return !(limb.leader && seg.p1.z() < c_.tree.first_lateral_height_m);
  }

  // Leaves per metre of wood: LeafConfig::per_metre, or what gives `area` m^2 per metre of row
  // (a blade's mean area kLeafBladeFill x width_ratio x E[length^2], lengths uniform).
  double LeavesPerMetre(double area) const {
    const LeafConfig& lc = c_.leaves;
    if (area <= 0.0) return lc.per_metre;
    double wood = 0.0;
    for (const Limb& limb : limbs_) {
      for (int k = 0; k < limb.count; ++k) {
        const Segment& seg = o_.branches[limb.first + k];
        if (Leafy(limb, seg)) wood += seg.length();
      }
    }
    const double lo = lc.length_m.lo, hi = lc.length_m.hi;
    const double blade = kLeafBladeFill * lc.width_ratio * (lo * lo + lo * hi + hi * hi) / 3.0;
    return wood > 0.0 ? area * c_.trees * c_.spacing_m / (wood * blade) : 0.0;
  }

  void GrowLeaves(const Limb& limb) {
    const LeafConfig& lc = c_.leaves;
    Rng& rng = leaf_rng_;
    for (int k = 0; k < limb.count; ++k) {
      const Segment& seg = o_.branches[limb.first + k];
      // Leaves grow on the fruiting canopy, not on the bare trunk below the first lateral.
      if (!Leafy(limb, seg)) continue;
      const int cluster = lc.cluster_leaves;
      const double expected = leaves_per_metre_ * seg.length() / cluster;
      const int n = static_cast<int>(expected) + (rng.Bernoulli(expected - std::floor(expected)));
      const Vector3d dir = (seg.p1 - seg.p0).normalized();
      const Vector3d e1 = AnyPerpendicular(dir);
      const Vector3d e2 = dir.cross(e1);
      for (int j = 0; j < n; ++j) {
        const double t = rng.Uniform();
        const double phi = rng.Uniform(0.0, 2.0 * M_PI);
        const Vector3d out = std::cos(phi) * e1 + std::sin(phi) * e2;
        const double r = seg.r0 + t * (seg.r1 - seg.r0);
        const Vector3d base =
            seg.p0 + t * (seg.p1 - seg.p0) + out * (r + rng.Uniform(lc.petiole_m.lo, lc.petiole_m.hi));
        if (cluster == 1) {
          // Blades point outwards and towards the branch tip, drooping a little.
          AddLeaf(limb, base, (0.6 * out + 0.5 * dir - 0.25 * Vector3d::UnitZ()).normalized());
          continue;
        }
        // A rosette round the tip of a spur that stands out from the branch towards its tip:
        // blades fan out evenly round the spur's axis, tilted along it, drooping a little.
        const Vector3d spur = (0.8 * out + 0.4 * dir).normalized();
        const Vector3d s1 = AnyPerpendicular(spur), s2 = spur.cross(s1);
        const int k = rng.UniformInt(cluster - cluster / 3, cluster + cluster / 3);
        const double a0 = rng.Uniform(0.0, 2.0 * M_PI);
        for (int i = 0; i < k; ++i) {
          const double a = a0 + 2.0 * M_PI * i / k + rng.Normal(0.0, 0.25);
          const Vector3d radial = std::cos(a) * s1 + std::sin(a) * s2;
          const Vector3d blade = (0.55 * spur + radial - 0.25 * Vector3d::UnitZ()).normalized();
          AddLeaf(limb, base + blade * rng.Uniform(0.003, 0.015), blade);
        }
      }
    }
  }

  // A leaf whose blade starts at `base` and points along `blade_mean` (perturbed, 20 deg sigma),
  // rolled about it, kept when it clears every fruit.
  void AddLeaf(const Limb& limb, const Vector3d& base, const Vector3d& blade_mean) {
    const LeafConfig& lc = c_.leaves;
    Rng& rng = leaf_rng_;
    const Vector3d blade = Perturb(blade_mean, 20.0, rng);
    Vector3d normal = Vector3d::UnitZ() - Vector3d::UnitZ().dot(blade) * blade;
    normal = normal.norm() > 1e-6 ? normal.normalized() : AnyPerpendicular(blade);
    normal = Eigen::AngleAxisd(rng.Normal(0.0, 35.0 * kDeg), blade) * normal;
    Leaf leaf;
    leaf.length = rng.Uniform(lc.length_m.lo, lc.length_m.hi);
    leaf.width = lc.width_ratio * leaf.length;
    leaf.thickness = lc.thickness_m;
    Eigen::Matrix3d R;
    R.col(0) = blade;
    R.col(1) = normal.cross(blade);
    R.col(2) = normal;
    leaf.X_WL.linear() = R;
    leaf.X_WL.translation() = base + blade * (0.5 * leaf.length);
    leaf.tree = limb.tree;
    // One draw a statement, blue first: the order in which a call's arguments are evaluated is
    // unspecified, and the same seed must give the same orchard whichever compiler built Pomona.
    const double blue = std::clamp(rng.Normal(0.11, 0.03), 0.0, 1.0);
    const double green = std::clamp(rng.Normal(0.40, 0.05), 0.0, 1.0);
    const double red = std::clamp(rng.Normal(0.17, 0.03), 0.0, 1.0);
    leaf.colour = Eigen::Vector3d(red, green, blue).cast<float>();
    const Vector3d half(0.5 * leaf.length, 0.5 * leaf.width, 0.5 * leaf.thickness);
    if (leaf.X_WL.translation().z() > 0.05 && LeafIsFree(leaf.X_WL, half)) o_.leaves.push_back(leaf);
  }

  const OrchardConfig& c_;
  Rng wood_rng_;
  Rng fruit_rng_;
  Rng leaf_rng_;
  double leaves_per_metre_ = 0.0;
  Orchard o_;
  std::vector<Limb> limbs_;
  Grid wood_grid_;   // o_'s branches, posts and wires
  Grid fruit_grid_;  // indices into o_.fruits
};

}  // namespace

Orchard GenerateOrchard(const OrchardConfig& config, std::uint64_t seed) {
  return Generator(config, seed).Run();
}

}  // namespace pomona
