#include "planning/pick_geometry.h"

#include <cmath>
#include <stdexcept>

namespace pomona {

namespace {
constexpr double kStemColumnHeight = 0.065;  // m above the fruit: stem (<= 40 mm) and spur (<= 25 mm)
constexpr double kStemColumnRadius = 0.025;  // m
}  // namespace

Eigen::Isometry3d GraspToolPose(const Eigen::Vector3d& flange, const Eigen::Vector3d& approach) {
  const Eigen::Vector3d z = approach.normalized();
  Eigen::Vector3d x = -Eigen::Vector3d::UnitZ() + z.z() * z;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = z.cross(x);
  X.linear().col(2) = z;
  X.translation() = flange;
  return X;
}

PickPoses PickPosesFor(const Eigen::Vector3d& c, const Eigen::Vector3d& a, double r, double margin, double shell,
                       double roll) {
  PickPoses p;
  const Eigen::AngleAxisd turn(roll, Eigen::Vector3d::UnitZ());
  p.grasp = GraspToolPose(c - a * (r + kPalmToFruit), a) * turn;
  p.pre_grasp = GraspToolPose(p.grasp.translation() - a * kPreGraspDistance, a) * turn;
  p.allowed = {{c, c, r + shell + margin},
               {c, c + Eigen::Vector3d(0, 0, r + kStemColumnHeight), kStemColumnRadius + margin}};
  return p;
}

double FingerRoll(const Eigen::Vector3d& c, const Eigen::Vector3d& a, double r,
                  const std::vector<Eigen::Vector3d>& obstacles, double margin) {
  constexpr double kFingerHalfWidth = 0.01;  // m, the proximal links are 2 cm wide
  const Eigen::Isometry3d X_TB = GraspToolPose(c - a * (r + kPalmToFruit), a).inverse();
  const double centre_z = r + kPalmToFruit;
  // Each point in the way of some finger: its azimuth about the axis (from the tool's x, where
  // finger 0 is; the others at 120 and 240 deg) and the angle a finger may be from it.
  std::vector<std::pair<double, double>> in_way;
  for (const Eigen::Vector3d& p : obstacles) {
    const Eigen::Vector3d v = X_TB * p;
    const double rho = std::hypot(v.x(), v.y());
    if (v.z() < 0.0 || v.z() > centre_z + 0.8 * r || rho < r - margin || rho > kFingerReach + margin) continue;
    in_way.emplace_back(std::atan2(v.y(), v.x()), std::asin(std::min(1.0, (kFingerHalfWidth + margin) / rho)));
  }
  double best = 0.0;
  size_t fewest = in_way.size() + 1;
  for (double step : {0.0, -1.0, 1.0, -2.0, 2.0, -3.0, 3.0}) {
    const double roll = step * kMaxFingerRoll / 3.0;
    size_t n = 0;
    for (const auto& [phi, half] : in_way) {
      for (int k = 0; k < 3; ++k) {
        if (std::abs(std::remainder(phi - roll - k * 2.0 * M_PI / 3.0, 2.0 * M_PI)) < half) {
          ++n;
          break;
        }
      }
    }
    if (n < fewest) fewest = n, best = roll;
  }
  return best;
}

Vector6d HomeConfiguration(const Ur5Ik& ik) {
  // Flange 0.2 m in front of the arm (towards the row, +y), 0.15 m aside and 0.3 m up, pointing
  // at the row and clear of the canopy (the wrist centre must stay d4 off the base axis).
  const Eigen::Isometry3d X_BT = GraspToolPose(Eigen::Vector3d(0.15, 0.2, 0.3), Eigen::Vector3d::UnitY());
  Vector6d seed;
  seed << M_PI / 2, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0.0;
  const std::vector<Vector6d> sols = ik.Solve(X_BT, seed);
  if (sols.empty()) throw std::logic_error("no IK solution for the home pose");
  return sols[0];
}

Vector6d ScanConfiguration() {
  Vector6d q;
  q << M_PI, 0.35, 0.9, -1.25, -M_PI / 2, 0.0;
  return q;
}

}  // namespace pomona
