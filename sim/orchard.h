#pragma once

// The generated orchard section: a fixed model (geometry and per-fruit properties), separate from
// the changing physics state in World. World frame: z up, the row along x, trunks on y = 0.
// All lengths in metres, masses in kilograms, forces in newtons, torques in newton metres.

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "common/scenario.h"

namespace pomona {

// A tapered segment between two points: branches, spurs, posts and wires. Colliders use a capsule
// (a cylinder for posts) of radius max(r0, r1) for wood, so nothing the mesh shows sticks out.
struct Segment {
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero();
  double r0 = 0.0;   // radius at p0
  double r1 = 0.0;   // radius at p1
  int tree = -1;     // owning tree, -1 for trellis parts
  double length() const { return (p1 - p0).norm(); }
  double max_radius() const { return r0 > r1 ? r0 : r1; }
};

// A leaf blade as a thin box. Leaf frame L: origin at the blade centre, x along the blade (from
// the petiole to the tip), y across it, z its normal.
struct Leaf {
  Eigen::Isometry3d X_WL = Eigen::Isometry3d::Identity();
  double length = 0.0;
  double width = 0.0;
  double thickness = 0.0;
  Eigen::Vector3f colour = Eigen::Vector3f::Zero();  // upper side, linear RGB in [0, 1]
  int tree = -1;
};

enum class FruitColour { kRed, kBicolour, kGreen };
const char* ToString(FruitColour c);

struct Fruit {
  int id = 0;                                  // stable id, 1-based (0 is reserved for "none")
  int tree = -1;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();       // p_WF at rest
  double radius = 0.0;
  double mass = 0.0;
  Eigen::Vector3d stem_anchor = Eigen::Vector3d::Zero();  // abscission point on the spur, in W
  double stem_length = 0.0;                    // anchor to the fruit surface
  double stem_diameter = 0.0;
  double pull_threshold_n = 0.0;               // stem tension that detaches on its own
  double twist_threshold_nm = 0.0;             // torque about the stem that detaches on its own
  double bend_threshold_nm = 0.0;              // bending moment at the anchor that detaches alone
  double bend_limit_rad = 0.0;                 // free swing of the stem at the anchor, each way
  double bend_stiffness_nm_per_rad = 0.0;      // of that swing
  double twist_stiffness_nm_per_rad = 0.0;     // about the stem; 0: twist is locked
  FruitColour colour_class = FruitColour::kRed;
  Eigen::Vector3f colour = Eigen::Vector3f::Zero();       // dominant skin colour
};

struct Tree {
  int id = 0;
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  double height = 0.0;
};

struct Orchard {
  std::uint64_t seed = 0;
  std::string architecture;
  std::vector<Tree> trees;
  std::vector<Segment> branches;  // leaders, laterals and spurs
  std::vector<Segment> posts;     // trellis posts (cylinders)
  std::vector<Segment> wires;     // trellis wires
  std::vector<Leaf> leaves;
  std::vector<Fruit> fruits;
  int fruits_requested = 0;       // what the scenario asked for; placement may fall short
};

// Distance from point p to the segment's axis (not to its surface).
double DistanceToAxis(const Segment& s, const Eigen::Vector3d& p);
// Distance between a sphere (centre c, radius r) and a capsule of radius max_radius; negative
// when they overlap.
double SphereCapsuleGap(const Eigen::Vector3d& c, double r, const Segment& s);

// Shortest distance between segments [p0, p1] and [q0, q1].
double SegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);
// The same from p0, d1 = p1 - p0, a = |d1|^2, q0, d2 = q1 - q0 and e = |d2|^2, for loops that
// keep a segment's own terms from call to call; SegmentDistance is this.
inline double SegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& d1, double a, const Eigen::Vector3d& q0,
                              const Eigen::Vector3d& d2, double e) {
  // Closest points minimise |p0 + s d1 - q0 - t d2| over s, t in [0, 1].
  const Eigen::Vector3d r = p0 - q0;
  const double f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= 1e-18 && e <= 1e-18) return r.norm();
  if (a <= 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + s * d1 - q0 - t * d2).norm();
}

// Shoulder of the arm placed as the scenario's robot section says (the UR5 base frame plus its
// d1 offset), in W.
Eigen::Vector3d ArmShoulder(const Scenario& scenario);
// Fruit whose centre lies within the arm's reach of its shoulder: indices into Orchard::fruits,
// and their number.
std::vector<int> FruitIndicesWithinReach(const Orchard& orchard, const Scenario& scenario);
int FruitWithinReach(const Orchard& orchard, const Scenario& scenario);

}  // namespace pomona
