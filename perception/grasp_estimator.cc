#include "perception/grasp_estimator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "common/grasp_geometry.h"

namespace pomona {
namespace {

constexpr double kMinRadius = 0.025, kMaxRadius = 0.06;  // m, apple sizes (FACTS: apples)

double SegmentPointDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Sphere x^2 + y^2 + z^2 + D x + E y + F z + G = 0 through the points, least squares.
bool FitSphere(const Points& pts, Eigen::Vector3d& c, double& r) {
  if (pts.size() < 4) return false;
  Eigen::MatrixXd A(pts.size(), 4);
  Eigen::VectorXd b(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    A.row(i) << pts[i].x(), pts[i].y(), pts[i].z(), 1.0;
    b[i] = -pts[i].squaredNorm();
  }
  const Eigen::Vector4d x = A.colPivHouseholderQr().solve(b);
  if (!x.allFinite()) return false;
  c = -0.5 * x.head<3>();
  const double r2 = c.squaredNorm() - x[3];
  if (!(r2 > 0.0)) return false;
  r = std::sqrt(r2);
  return true;
}

}  // namespace

void DescribeView(const RgbdFrame& frame, GraspEstimate& e) {
  e.camera = frame.camera;
  e.camera_W = frame.X_WC.translation();
  e.view_distance_m = (e.centre_W - e.camera_W).norm();
  e.euler = ApproachEuler(frame.X_WC.linear().transpose() * e.approach_W);
}

OracleGraspEstimator::OracleGraspEstimator(double centre_noise_m, double angle_noise_deg, std::uint64_t seed)
    : centre_noise_m_(centre_noise_m), angle_noise_rad_(angle_noise_deg * M_PI / 180.0), rng_(seed, "oracle_grasp") {}

GraspEstimate OracleGraspEstimator::Estimate(const GraspInput& in) {
  GraspEstimate e;
  for (const FruitTruth& t : in.frame->truth) {
    if (t.id != in.detection->label) continue;
    e.ok = true;
    e.radius = t.radius;
    e.centre_W = t.centre_W;
    e.approach_W = t.approach_W;
    if (centre_noise_m_ > 0.0) {
      for (int k = 0; k < 3; ++k) e.centre_W[k] += rng_.Normal(0.0, centre_noise_m_);
    }
    if (angle_noise_rad_ > 0.0) {
      // Tilt about a random axis perpendicular to the approach.
      const Eigen::Vector3d any = std::abs(e.approach_W.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
      const Eigen::Vector3d u = e.approach_W.cross(any).normalized();
      const Eigen::Vector3d axis =
          Eigen::AngleAxisd(rng_.Uniform(0.0, 2.0 * M_PI), e.approach_W) * u;
      e.approach_W = Eigen::AngleAxisd(rng_.Normal(0.0, angle_noise_rad_), axis) * e.approach_W;
    }
    DescribeView(*in.frame, e);
    break;
  }
  return e;
}

GraspEstimate ClassicalGraspEstimator::Estimate(const GraspInput& in) {
  GraspEstimate e;
  const Points fruit = VoxelDownsample(in.fruit_W, 0.004);
  if (fruit.size() < 8) return e;
  const Eigen::Vector3d eye = in.frame->X_WC.translation();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : fruit) mean += p;
  mean /= static_cast<double>(fruit.size());
  const double surface = (mean - eye).norm();
  // Inlier band: the D435's depth noise at this distance (Z^2 subpixel / (f B)), at least 4 mm.
  const double band = std::max(0.004, 3.0 * surface * surface * 0.08 / (in.frame->intrinsics.fx * 0.05));
  auto plausible = [&](const Eigen::Vector3d& c, double r) {
    return r >= kMinRadius && r <= kMaxRadius && (c - eye).norm() > surface;
  };
  Rng rng(fruit.size(), "sphere_ransac");  // the same points give the same fit
  Eigen::Vector3d best_c = mean;
  double best_r = 0.0;
  size_t best_inliers = 0;
  const int n = static_cast<int>(fruit.size());
  for (int it = 0; it < 200; ++it) {
    Points sample;
    for (int k = 0; k < 4; ++k) sample.push_back(fruit[rng.UniformInt(0, n - 1)]);
    Eigen::Vector3d c;
    double r;
    if (!FitSphere(sample, c, r) || !plausible(c, r)) continue;
    size_t inliers = 0;
    for (const Eigen::Vector3d& p : fruit) inliers += std::abs((p - c).norm() - r) < band;
    if (inliers > best_inliers) {
      best_inliers = inliers;
      best_c = c;
      best_r = r;
    }
  }
  if (best_inliers > 0) {
    Points inliers;
    for (const Eigen::Vector3d& p : fruit) {
      if (std::abs((p - best_c).norm() - best_r) < band) inliers.push_back(p);
    }
    Eigen::Vector3d c;
    double r;
    if (FitSphere(inliers, c, r) && plausible(c, r)) {
      best_c = c;
      best_r = r;
    }
  } else {
    // No plausible sphere (too few or too noisy points): an apple-sized one behind the mean.
    best_r = 0.037;
    best_c = mean + (mean - eye).normalized() * best_r;
  }
  e.ok = true;
  e.centre_W = best_c;
  e.radius = best_r;

  const Eigen::Vector3d sight = (best_c - eye).normalized();
  const Points obstacles = CylinderObstacles(VoxelDownsample(in.obstacles_W, 0.01), best_c, best_r, sight);
  const std::vector<Eigen::Vector3d> dirs = ApproachCandidates(sight);
  std::vector<double> clearance(dirs.size());
  for (size_t i = 0; i < dirs.size(); ++i) clearance[i] = CylinderClearance(obstacles, best_c, best_r, dirs[i]);
  e.approach_W = dirs[ChooseApproach(clearance)];
  DescribeView(*in.frame, e);
  return e;
}

Points CylinderObstacles(const Points& obstacles, const Eigen::Vector3d& centre, double radius,
                         const Eigen::Vector3d& sight) {
  Points out;
  for (const Eigen::Vector3d& p : obstacles) {
    if ((p - centre).dot(sight) < 0.0 && (p - centre).norm() > radius + 0.01) out.push_back(p);
  }
  return out;
}

double CylinderClearance(const Points& points, const Eigen::Vector3d& centre, double radius, const Eigen::Vector3d& d,
                         double below) {
  const Eigen::Vector3d q0 = centre - d * (radius + kGripperNear), q1 = centre - d * kGripperFar;
  double c = 1e3;
  for (const Eigen::Vector3d& p : points) {
    c = std::min(c, SegmentPointDistance(q0, q1, p) - kGripperRadius);
    if (c < below) break;
  }
  return c;
}

}  // namespace pomona
