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

Eigen::Vector3d ArmShoulder(const RobotConfig& robot) {
  constexpr double kUr5D1 = 0.089159;  // FACTS: UR5 CB3 DH
  return Eigen::Vector3d(robot.x_m, -robot.row_distance_m, robot.arm_height_m + kUr5D1);
}

int FruitWithinReach(const Orchard& orchard, const RobotConfig& robot) {
  const Eigen::Vector3d shoulder = ArmShoulder(robot);
  int n = 0;
  for (const Fruit& f : orchard.fruits) n += (f.centre - shoulder).norm() <= robot.reach_m;
  return n;
}

}  // namespace pomona
