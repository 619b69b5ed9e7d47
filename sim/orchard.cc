#include "sim/orchard.h"

#include <algorithm>

namespace pomona {

const char* ToString(FruitColour c) {
  switch (c) {
    case FruitColour::kRed:
      return "red";
    case FruitColour::kBicolour:
      return "bicolour";
    case FruitColour::kGreen:
      return "green";
  }
  return "red";
}

double DistanceToAxis(const Segment& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = s.p1 - s.p0;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - s.p0).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (s.p0 + t * d - p).norm();
}

double SphereCapsuleGap(const Eigen::Vector3d& c, double r, const Segment& s) {
  return DistanceToAxis(s, c) - r - s.max_radius();
}

double SegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0;
  return SegmentDistance(p0, d1, d1.squaredNorm(), q0, d2, d2.squaredNorm());
}

Eigen::Vector3d ArmShoulder(const Scenario& s) {
  constexpr double kUr5D1 = 0.089159;  // FACTS: UR5 CB3 DH
  return Eigen::Vector3d(s.robot.x_m, -ArmDistanceFromTrunks(s), s.robot.arm_height_m + kUr5D1);
}

std::vector<int> FruitIndicesWithinReach(const Orchard& orchard, const Scenario& s) {
  const Eigen::Vector3d shoulder = ArmShoulder(s);
  std::vector<int> out;
  for (size_t i = 0; i < orchard.fruits.size(); ++i) {
    if ((orchard.fruits[i].centre - shoulder).norm() <= s.robot.reach_m) out.push_back(static_cast<int>(i));
  }
  return out;
}

int FruitWithinReach(const Orchard& orchard, const Scenario& s) {
  return static_cast<int>(FruitIndicesWithinReach(orchard, s).size());
}

}  // namespace pomona
