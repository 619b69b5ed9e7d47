#include "episode/scene_points.h"

#include <cmath>

namespace pomona {

std::vector<Eigen::Vector3d> ObstaclePointsInBase(const Orchard& o, const Eigen::Isometry3d& X_WB,
                                                  double spacing) {
  const Eigen::Isometry3d X_BW = X_WB.inverse();
  std::vector<Eigen::Vector3d> out;
  for (const auto* list : {&o.branches, &o.posts, &o.wires}) {
    for (const Segment& s : *list) {
      const Eigen::Vector3d d = s.p1 - s.p0;
      const double len = d.norm();
      if (len <= 0.0) continue;
      const Eigen::Vector3d axis = d / len, e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
      const int along = std::max(1, static_cast<int>(std::ceil(len / spacing)));
      for (int i = 0; i <= along; ++i) {
        const double t = static_cast<double>(i) / along;
        const double r = s.r0 + t * (s.r1 - s.r0);
        const int around = std::max(3, static_cast<int>(std::ceil(2 * M_PI * r / spacing)));
        for (int k = 0; k < around; ++k) {
          const double a = 2 * M_PI * k / around;
          out.push_back(X_BW * (s.p0 + t * d + r * (std::cos(a) * e1 + std::sin(a) * e2)));
        }
      }
    }
  }
  return out;
}

}  // namespace pomona
