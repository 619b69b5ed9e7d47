#include "common/grasp_geometry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace pomona {

std::vector<Eigen::Vector3d> ApproachCandidates(const Eigen::Vector3d& axis, int samples, double phase) {
  const Eigen::Vector3d helper =
      std::abs(axis.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d e1 = axis.cross(helper).normalized(), e2 = axis.cross(e1);
  std::vector<Eigen::Vector3d> out{axis};
  const double cos_min = std::cos(kApproachCone);
  for (int k = 0; k < samples; ++k) {
    const double cos_t = 1.0 - (k + 0.5) / samples * (1.0 - cos_min);
    const double sin_t = std::sqrt(1.0 - cos_t * cos_t);
    const double phi = k * M_PI * (3.0 - std::sqrt(5.0)) + phase;
    out.push_back(cos_t * axis + sin_t * (std::cos(phi) * e1 + std::sin(phi) * e2));
  }
  return out;
}

size_t ChooseApproach(const std::vector<double>& clearance) {
  const double wanted = std::min(*std::max_element(clearance.begin(), clearance.end()), kSafeClearance);
  size_t pick = 0;
  while (clearance[pick] < wanted - 1e-3) ++pick;
  return pick;
}

std::array<double, 3> ApproachEuler(const Eigen::Vector3d& a) {
  auto clamp45 = [](double x) { return std::clamp(x, -M_PI / 4.0, M_PI / 4.0); };
  return {clamp45(std::atan2(-a.y(), a.z())), clamp45(std::asin(std::clamp(a.x(), -1.0, 1.0))), 0.0};
}

}  // namespace pomona
