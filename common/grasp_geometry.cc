#include "common/grasp_geometry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace pomona {

namespace {

// Two unit vectors that make a right-handed frame with the unit `axis`.
void Across(const Eigen::Vector3d& axis, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d helper =
      std::abs(axis.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  e1 = axis.cross(helper).normalized();
  e2 = axis.cross(e1);
}

// The clearance the rule wants given the candidates': their best, capped at kSafeClearance,
// less 1 mm.
double WantedClearance(const std::vector<double>& clearance) {
  return std::min(*std::max_element(clearance.begin(), clearance.end()), kSafeClearance) - 1e-3;
}

}  // namespace

std::vector<Eigen::Vector3d> ApproachCandidates(const Eigen::Vector3d& axis, int samples, double phase) {
  Eigen::Vector3d e1, e2;
  Across(axis, e1, e2);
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
  const double wanted = WantedClearance(clearance);
  size_t pick = 0;
  while (clearance[pick] < wanted) ++pick;
  return pick;
}

Eigen::Vector3d RefinedApproach(const Eigen::Vector3d& sight, const ClearanceFn& clearance,
                                double* chosen_clearance, double lipschitz) {
  const std::vector<Eigen::Vector3d> dirs = ApproachCandidates(sight);
  std::vector<double> c(dirs.size());
  // The choice needs each candidate's clearance only up to kSafeClearance, the answer's in full.
  constexpr double kAll = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < dirs.size(); ++i) c[i] = clearance(dirs[i], -kAll, kSafeClearance);
  const size_t pick = ChooseApproach(c);
  Eigen::Vector3d best = dirs[pick];
  double best_c = c[pick] >= kSafeClearance ? clearance(best, -kAll, kAll) : c[pick];
  if (pick > 0) {
    const double wanted = WantedClearance(c);
    double best_t = std::acos(std::clamp(best.dot(sight), -1.0, 1.0));
    Eigen::Vector3d e1, e2;
    Across(sight, e1, e2);
    // Every azimuth walks out through the same angles: their cosines and sines once.
    std::vector<std::array<double, 3>> walk;  // t, cos t, sin t
    for (double t = kRefineStep; t - kRefineStep < best_t; t += kRefineStep) walk.push_back({t, std::cos(t), std::sin(t)});
    for (int k = 0; k < kRefineAzimuths; ++k) {
      const double phi = 2.0 * M_PI * k / kRefineAzimuths;
      const Eigen::Vector3d across = std::cos(phi) * e1 + std::sin(phi) * e2;
      auto ray = [&](double t) -> Eigen::Vector3d { return std::cos(t) * sight + std::sin(t) * across; };
      // The walk and the bisection only ask whether a ray reaches the wanted clearance; the
      // answer's own is measured in full once found.
      for (size_t j = 0; j < walk.size() && walk[j][0] - kRefineStep < best_t; ++j) {
        const double t = walk[j][0];
        const double ct = clearance(walk[j][1] * sight + walk[j][2] * across, wanted, wanted);
        if (ct < wanted) {
          // ct is no less than the clearance here, which can grow by at most lipschitz per rad.
          while (lipschitz > 0.0 && j + 1 < walk.size() && ct + lipschitz * (walk[j + 1][0] - t) < wanted - 1e-9) ++j;
          continue;
        }
        double lo = t - kRefineStep, hi = t;  // lo short of the wanted clearance, hi not
        while (hi - lo > 1e-4) {
          const double mid = 0.5 * (lo + hi);
          (clearance(ray(mid), wanted, wanted) >= wanted ? hi : lo) = mid;
        }
        if (hi < best_t) best_t = hi, best = ray(hi), best_c = clearance(best, -kAll, kAll);
        break;
      }
    }
  }
  if (chosen_clearance) *chosen_clearance = best_c;
  return best;
}

std::array<double, 3> ApproachEuler(const Eigen::Vector3d& a) {
  auto clamp45 = [](double x) { return std::clamp(x, -M_PI / 4.0, M_PI / 4.0); };
  return {clamp45(std::atan2(-a.y(), a.z())), clamp45(std::asin(std::clamp(a.x(), -1.0, 1.0))), 0.0};
}

double ApproachAngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

Eigen::Vector3d TurnApproach(const Eigen::Vector3d& a, const Eigen::Vector2d& offset) {
  const double angle = std::min(offset.norm(), kApproachCone);
  if (angle <= 0.0) return a;
  Eigen::Vector3d e1 = a.cross(Eigen::Vector3d::UnitZ());
  e1 = e1.norm() < 1e-9 ? Eigen::Vector3d::UnitX() : e1.normalized();
  const Eigen::Vector3d e2 = a.cross(e1).normalized();
  const Eigen::Vector3d axis = (offset[0] * e1 + offset[1] * e2).normalized();
  return (Eigen::AngleAxisd(angle, axis) * a).normalized();
}

}  // namespace pomona
