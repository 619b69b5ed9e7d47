#include "planning/trajectory_timing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace pomona {
namespace {

using Eigen::VectorXd;

constexpr double kEps = 1e-9;

// One piece of the blended path, parametrised by arc length from its start.
struct Piece {
  bool arc = false;
  double length = 0.0;
  VectorXd start, direction;     // straight piece
  VectorXd centre, x, y;         // arc: centre + r (x cos(s/r) + y sin(s/r))
  double radius = 0.0;

  VectorXd Position(double s) const {
    if (!arc) return start + s * direction;
    const double a = s / radius;
    return centre + radius * (x * std::cos(a) + y * std::sin(a));
  }
  VectorXd Tangent(double s) const {
    if (!arc) return direction;
    const double a = s / radius;
    return -x * std::sin(a) + y * std::cos(a);
  }
  VectorXd Curvature(double s) const {
    if (!arc) return VectorXd::Zero(direction.size());
    const double a = s / radius;
    return -(x * std::cos(a) + y * std::sin(a)) / radius;
  }
};

class BlendedPath {
 public:
  BlendedPath(const std::vector<VectorXd>& p, double tolerance) {
    VectorXd cur = p.front();
    for (size_t i = 1; i + 1 < p.size(); ++i) {
      const VectorXd in = p[i] - p[i - 1], out = p[i + 1] - p[i];
      const VectorXd y1 = in.normalized(), y2 = out.normalized();
      const double angle = std::acos(std::clamp(y1.dot(y2), -1.0, 1.0));
      if (angle < 1e-6) continue;  // no corner here
      // Blend distance: within the tolerance, and at most half of each neighbouring segment.
      double l = std::min({0.5 * in.norm(), 0.5 * out.norm(),
                           tolerance * std::sin(0.5 * angle) / (1.0 - std::cos(0.5 * angle))});
      const double r = l / std::tan(0.5 * angle);
      AddLine(cur, p[i] - l * y1);
      Piece a;
      a.arc = true;
      a.radius = r;
      a.centre = p[i] + (y2 - y1).normalized() * (r / std::cos(0.5 * angle));
      a.x = (p[i] - l * y1 - a.centre) / r;
      a.y = y1;
      a.length = angle * r;
      Add(a);
      cur = p[i] + l * y2;
    }
    AddLine(cur, p.back());
  }
  double length() const { return total_; }
  // The piece at s and s measured from its start.
  const Piece& At(double s, double& local) const {
    size_t i = std::upper_bound(starts_.begin(), starts_.end(), s) - starts_.begin();
    i = i == 0 ? 0 : i - 1;
    i = std::min(i, pieces_.size() - 1);
    local = std::clamp(s - starts_[i], 0.0, pieces_[i].length);
    return pieces_[i];
  }

 private:
  void AddLine(const VectorXd& a, const VectorXd& b) {
    const double len = (b - a).norm();
    if (len < kEps) return;
    Piece p;
    p.start = a;
    p.direction = (b - a) / len;
    p.length = len;
    Add(p);
  }
  void Add(const Piece& p) {
    starts_.push_back(total_);
    pieces_.push_back(p);
    total_ += p.length;
  }
  std::vector<Piece> pieces_;
  std::vector<double> starts_;
  double total_ = 0.0;
};

// Path acceleration bounds [lo, hi] at squared path speed u from -a <= q' x + q'' u <= a;
// false when no acceleration keeps every joint within its limit.
bool AccelerationBounds(const VectorXd& dq, const VectorXd& ddq, const VectorXd& amax, double u,
                        double& lo, double& hi) {
  lo = -std::numeric_limits<double>::infinity();
  hi = std::numeric_limits<double>::infinity();
  for (int j = 0; j < dq.size(); ++j) {
    const double c = ddq[j] * u;
    if (std::abs(dq[j]) < kEps) {
      if (std::abs(c) > amax[j]) return false;
      continue;
    }
    double a = (-amax[j] - c) / dq[j], b = (amax[j] - c) / dq[j];
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
  return lo <= hi;
}

}  // namespace

JointTrajectory TimeOptimalTrajectory(const std::vector<VectorXd>& waypoints, const VectorXd& vmax,
                                      const VectorXd& amax, const TimingOptions& options) {
  if (waypoints.empty()) throw std::invalid_argument("TimeOptimalTrajectory: no waypoints");
  const int n = static_cast<int>(vmax.size());
  if (amax.size() != n || (vmax.array() <= 0).any() || (amax.array() <= 0).any()) {
    throw std::invalid_argument("TimeOptimalTrajectory: limits must be positive and of one size");
  }
  std::vector<VectorXd> pts;
  for (const VectorXd& w : waypoints) {
    if (w.size() != n) throw std::invalid_argument("TimeOptimalTrajectory: waypoint size mismatch");
    if (pts.empty() || (w - pts.back()).norm() > kEps) pts.push_back(w);
  }
  JointTrajectory out;
  if (pts.size() == 1) {
    out.times = {0.0};
    out.positions = {pts.front()};
    out.velocities = {VectorXd::Zero(n)};
    return out;
  }
  const BlendedPath path(pts, options.blend_tolerance);
  const int N = std::max(2, static_cast<int>(std::ceil(path.length() / options.grid_step)));
  const double ds = path.length() / N;
  std::vector<VectorXd> dq(N + 1), ddq(N + 1);
  std::vector<double> umax(N + 1);
  for (int k = 0; k <= N; ++k) {
    double local;
    const Piece& p = path.At(k * ds, local);
    dq[k] = p.Tangent(local);
    ddq[k] = p.Curvature(local);
    // Maximum-velocity curve: the velocity limits, and the largest u the accelerations allow.
    double u = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      if (std::abs(dq[k][j]) > kEps) u = std::min(u, std::pow(vmax[j] / std::abs(dq[k][j]), 2));
    }
    double lo, hi, a = 0.0, b = u;
    if (!AccelerationBounds(dq[k], ddq[k], amax, b, lo, hi)) {
      for (int it = 0; it < 60; ++it) {
        const double m = 0.5 * (a + b);
        (AccelerationBounds(dq[k], ddq[k], amax, m, lo, hi) ? a : b) = m;
      }
      u = a;
    }
    umax[k] = u;
  }
  // Backward pass at maximum deceleration: the largest u at each point from which the end can
  // still be reached at rest.
  std::vector<double> U(N + 1);
  U[N] = 0.0;
  for (int k = N - 1; k >= 0; --k) {
    // Decelerate as hard as allowed at both ends of the step (its path acceleration is
    // constant); feasible when that reaches U[k + 1] or less.
    auto feasible = [&](double u) {
      double lo, hi;
      if (!AccelerationBounds(dq[k], ddq[k], amax, u, lo, hi)) return false;
      double x = lo;
      for (int it = 0; it < 3; ++it) {
        double lo1, hi1;
        if (!AccelerationBounds(dq[k + 1], ddq[k + 1], amax, std::max(0.0, u + 2.0 * ds * x), lo1, hi1)) {
          return false;
        }
        x = std::max(lo, lo1);
        if (x > std::min(hi, hi1)) return false;
      }
      return u + 2.0 * ds * x <= U[k + 1] + 1e-12;
    };
    if (feasible(umax[k])) {
      U[k] = umax[k];
      continue;
    }
    double a = 0.0, b = umax[k];
    for (int it = 0; it < 60; ++it) {
      const double m = 0.5 * (a + b);
      (feasible(m) ? a : b) = m;
    }
    U[k] = a;
  }
  // Forward pass at maximum acceleration, kept under the backward curve.
  std::vector<double> u(N + 1);
  u[0] = 0.0;
  for (int k = 0; k < N; ++k) {
    double lo, hi;
    if (!AccelerationBounds(dq[k], ddq[k], amax, u[k], lo, hi)) hi = 0.0;
    // The same acceleration must be allowed at the step's far end too.
    for (int it = 0; it < 4; ++it) {
      double lo1, hi1;
      const double u1 = std::clamp(u[k] + 2.0 * ds * hi, 0.0, U[k + 1]);
      if (!AccelerationBounds(dq[k + 1], ddq[k + 1], amax, u1, lo1, hi1)) {
        hi *= 0.5;
        continue;
      }
      if (hi1 >= hi) break;
      hi = hi1;
    }
    u[k + 1] = std::clamp(u[k] + 2.0 * ds * hi, 0.0, U[k + 1]);
  }
  u[N] = 0.0;
  std::vector<double> t(N + 1, 0.0);
  for (int k = 0; k < N; ++k) {
    const double v = std::sqrt(u[k]) + std::sqrt(u[k + 1]);
    t[k + 1] = t[k] + (v > kEps ? 2.0 * ds / v : 0.0);
  }
  // Sample at the controller rate; within a grid step the path acceleration is constant.
  const double total = t[N];
  const int samples = std::max(1, static_cast<int>(std::ceil(total / options.dt)));
  int k = 0;
  for (int i = 0; i <= samples; ++i) {
    const double ti = std::min(total, i * options.dt);
    while (k + 1 < N && t[k + 1] <= ti) ++k;
    const double sd0 = std::sqrt(u[k]);
    const double sdd = (u[k + 1] - u[k]) / (2.0 * ds);
    const double tau = ti - t[k];
    const double s = std::min(path.length(), k * ds + sd0 * tau + 0.5 * sdd * tau * tau);
    const double sd = std::max(0.0, sd0 + sdd * tau);
    double local;
    const Piece& p = path.At(s, local);
    out.times.push_back(ti);
    out.positions.push_back(p.Position(local));
    out.velocities.push_back(p.Tangent(local) * sd);
  }
  out.positions.front() = pts.front();
  out.velocities.front().setZero();
  out.positions.back() = pts.back();
  out.velocities.back().setZero();
  return out;
}

}  // namespace pomona
