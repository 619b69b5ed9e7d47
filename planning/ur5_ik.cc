#include "planning/ur5_ik.h"

#include <algorithm>
#include <cmath>

namespace pomona {
namespace {

constexpr double kSingular = 1e-9;  // |sin q5| below this: wrist singularity

// Standard DH link transform Rz(theta) Tz(d) Tx(a) Rx(alpha).
Eigen::Isometry3d Dh(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0, sa, ca;
  T.translation() << a * ct, a * st, d;
  return T;
}

// Clamps |x| <= 1 when it is only numerically over; returns false when it really is.
bool ClampUnit(double& x) {
  if (std::abs(x) > 1.0 + 1e-10) return false;
  x = std::clamp(x, -1.0, 1.0);
  return true;
}

// x wrapped into [-pi, pi] (no trigonometry: this runs 48 times per call).
double Wrap(double x) { return x - 2.0 * M_PI * std::nearbyint(x / (2.0 * M_PI)); }

}  // namespace

Vector6d Ur5Ik::DefaultLower() {
  Vector6d v;
  v << -2 * M_PI, -2 * M_PI, -M_PI, -2 * M_PI, -2 * M_PI, -2 * M_PI;
  return v;
}
Vector6d Ur5Ik::DefaultUpper() { return -DefaultLower(); }

Ur5Ik::Ur5Ik(Ur5Dh dh, Vector6d lower, Vector6d upper) : dh_(dh), lower_(lower), upper_(upper) {}

Eigen::Isometry3d Ur5Ik::Forward(const Vector6d& q) const {
  const Ur5Dh& p = dh_;
  return Dh(q[0], p.d1, 0, M_PI / 2) * Dh(q[1], 0, p.a2, 0) * Dh(q[2], 0, p.a3, 0) *
         Dh(q[3], p.d4, 0, M_PI / 2) * Dh(q[4], p.d5, 0, -M_PI / 2) * Dh(q[5], p.d6, 0, 0);
}

std::vector<Vector6d> Ur5Ik::Solve(const Eigen::Isometry3d& X_BT, const Vector6d& seed) const {
  const Ur5Dh& p = dh_;
  std::vector<Vector6d> out;
  out.reserve(8);
  // Wrist centre (frame 5 origin): one flange offset back along the tool axis.
  const Eigen::Vector3d p5 = X_BT.translation() - p.d6 * X_BT.linear().col(2);
  const double r = std::hypot(p5.x(), p5.y());
  if (r < std::abs(p.d4)) return out;  // too close to the base axis
  const double psi = std::atan2(p5.y(), p5.x());
  const double phi = std::asin(std::clamp(p.d4 / r, -1.0, 1.0));
  for (double q1 : {psi + phi, psi + M_PI - phi}) {
    // The flange in frame 1 (after joint 1); its height there fixes q5.
    const Eigen::Isometry3d X_1T = Dh(q1, p.d1, 0, M_PI / 2).inverse() * X_BT;
    double c5 = (X_1T.translation().z() - p.d4) / p.d6;
    if (!ClampUnit(c5)) continue;
    for (double s5sign : {1.0, -1.0}) {
      const double q5 = s5sign * std::acos(c5);
      const double s5 = std::sin(q5);
      // R_1T = Rz(q234) Ry(-q5) Rz(q6).
      const Eigen::Matrix3d& R = X_1T.linear();
      double q6, q234;
      if (std::abs(s5) > kSingular) {
        q6 = std::atan2(-R(2, 1) / s5, R(2, 0) / s5);
        q234 = std::atan2(-R(1, 2) / s5, -R(0, 2) / s5);
      } else {
        // Singular: q6 from the seed, q234 from what is left: Rz(q234) = R Rz(q6)^T Ry(-q5)^T.
        q6 = seed[5];
        const Eigen::Matrix3d Rz234 = R * Eigen::AngleAxisd(-q6, Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(q5, Eigen::Vector3d::UnitY());
        q234 = std::atan2(Rz234(1, 0), Rz234(0, 0));
      }
      // Frame 4 origin in frame 1: the flange minus Rz(q234) Rx(pi/2) p46, where p46 is the
      // flange in frame 4, (-d6 s5, d6 c5, d5); Rx(pi/2) maps it to (-d6 s5, -d5, d6 c5).
      const double c234 = std::cos(q234), s234 = std::sin(q234);
      const double u = -p.d6 * s5, v = -p.d5;
      const double x = X_1T.translation().x() - (c234 * u - s234 * v);
      const double y = X_1T.translation().y() - (s234 * u + c234 * v);
      double c3 = (x * x + y * y - p.a2 * p.a2 - p.a3 * p.a3) / (2.0 * p.a2 * p.a3);
      if (!ClampUnit(c3)) continue;
      for (double s3sign : {1.0, -1.0}) {
        const double q3 = s3sign * std::acos(c3);
        const double q2 = std::atan2(y, x) - std::atan2(p.a3 * std::sin(q3), p.a2 + p.a3 * std::cos(q3));
        const double q4 = q234 - q2 - q3;
        Vector6d q;
        q << q1, q2, q3, q4, q5, q6;
        // Each joint: the 2 pi-equivalent nearest the seed, then the limits.
        bool ok = true;
        for (int i = 0; i < 6 && ok; ++i) {
          double v = seed[i] + Wrap(q[i] - seed[i]);
          if (v > upper_[i]) v -= 2 * M_PI;
          if (v < lower_[i]) v += 2 * M_PI;
          ok = v >= lower_[i] - 1e-12 && v <= upper_[i] + 1e-12;
          q[i] = v;
        }
        if (ok) out.push_back(q);
      }
    }
  }
  // Insertion sort by distance from the seed (at most 8 entries).
  double dist[8];
  for (size_t i = 0; i < out.size(); ++i) dist[i] = (out[i] - seed).squaredNorm();
  for (size_t i = 1; i < out.size(); ++i) {
    for (size_t j = i; j > 0 && dist[j] < dist[j - 1]; --j) {
      std::swap(dist[j], dist[j - 1]);
      std::swap(out[j], out[j - 1]);
    }
  }
  return out;
}

StraightLineIk SolveStraightLine(const Ur5Ik& ik, const Vector6d& start,
                                 const Eigen::Isometry3d& X_from, const Eigen::Isometry3d& X_to,
                                 int steps, double max_jump,
                                 const std::function<bool(const Vector6d&, const Vector6d&)>& accept) {
  StraightLineIk out;
  out.path = {start};
  const double length = (X_to.translation() - X_from.translation()).norm();
  const Eigen::Quaterniond q0(X_from.linear()), q1(X_to.linear());
  for (int k = 1; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = q0.slerp(s, q1).toRotationMatrix();
    X.translation() = X_from.translation() + s * (X_to.translation() - X_from.translation());
    const std::vector<Vector6d> sols = ik.Solve(X, out.path.back());
    out.failed_at_m = s * length;
    if (sols.empty()) {
      out.failure = StraightLineIk::Failure::kNoIk;
      return out;
    }
    if ((sols[0] - out.path.back()).cwiseAbs().maxCoeff() > max_jump) {
      out.failure = StraightLineIk::Failure::kJump;
      return out;
    }
    if (accept && !accept(out.path.back(), sols[0])) {
      out.failure = StraightLineIk::Failure::kRejected;
      return out;
    }
    out.path.push_back(sols[0]);
  }
  out.failed_at_m = 0.0;
  return out;
}

}  // namespace pomona
