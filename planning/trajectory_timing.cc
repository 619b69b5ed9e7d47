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

// The largest squared path speed u at which AccelerationBounds holds. Each joint's bounds are
// linear in u (lo_j = -a_j / |q'_j| - r_j u, hi_j = a_j / |q'_j| - r_j u with r_j = q''_j / q'_j),
// and all hold at u = 0, so the feasible u form an interval whose end is the first u at which
// some lo_i meets some hi_j, or a joint with q'_j = 0 reaches its limit through q''_j u alone.
// The result is kept a hair (1e-12 relative) inside, so that the bounds hold there in rounding.
double LargestFeasibleSpeed(const VectorXd& dq, const VectorXd& ddq, const VectorXd& amax) {
  double u = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(dq.size());
  for (int i = 0; i < n; ++i) {
    if (std::abs(dq[i]) < kEps) {
      if (ddq[i] != 0.0) u = std::min(u, amax[i] / std::abs(ddq[i]));
      continue;
    }
    for (int j = 0; j < n; ++j) {
      if (j == i || std::abs(dq[j]) < kEps) continue;
      const double closing = ddq[j] / dq[j] - ddq[i] / dq[i];
      if (closing > 0.0) u = std::min(u, (amax[i] / std::abs(dq[i]) + amax[j] / std::abs(dq[j])) / closing);
    }
  }
  return u * (1.0 - 1e-12);
}

// Bisection for the largest u in [lo, hi] with ok(u), for ok true at lo and monotone, to a
// relative 1e-10 of the bracket's top: far below anything a timing at 240 Hz resolves.
template <class Ok>
double LargestOk(double lo, double hi, Ok&& ok) {
  while (hi - lo > 1e-10 * hi) {
    const double m = 0.5 * (lo + hi);
    (ok(m) ? lo : hi) = m;
  }
  return lo;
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
    umax[k] = std::min(u, LargestFeasibleSpeed(dq[k], ddq[k], amax));
  }
  // Backward pass at maximum deceleration: the largest u at each point from which the end can
  // still be reached at rest.
  std::vector<double> U(N + 1);
  U[N] = 0.0;
  for (int k = N - 1; k >= 0; --k) {
    // Decelerate as hard as allowed at both ends of the step (its path acceleration is
    // constant): the squared speed that reaches the far end, or infinity where no acceleration
    // is allowed. Feasible when that is U[k + 1] or less.
    constexpr double kNone = std::numeric_limits<double>::infinity();
    auto arrival = [&](double u) {
      double lo, hi;
      if (!AccelerationBounds(dq[k], ddq[k], amax, u, lo, hi)) return kNone;
      double x = lo;
      for (int it = 0; it < 3; ++it) {
        double lo1, hi1;
        if (!AccelerationBounds(dq[k + 1], ddq[k + 1], amax, std::max(0.0, u + 2.0 * ds * x), lo1, hi1)) {
          return kNone;
        }
        x = std::max(lo, lo1);
        if (x > std::min(hi, hi1)) return kNone;
      }
      return u + 2.0 * ds * x;
    };
    auto feasible = [&](double u) { return arrival(u) <= U[k + 1] + 1e-12; };
    const double top = arrival(umax[k]);
    if (top <= U[k + 1] + 1e-12) {
      U[k] = umax[k];
      continue;
    }
    // Arriving at U[k + 1] or slower is the usual answer's neighbourhood: start there when it is
    // feasible. Within one set of active limits the arrival is linear in u, so the secant
    // through the bracket's ends usually lands on the answer: a bracket of 1e-9 round it leaves
    // the bisection a few steps.
    double lo = std::min(U[k + 1], umax[k]), hi = umax[k];
    const double low = arrival(lo);
    if (low > U[k + 1] + 1e-12) {
      lo = 0.0;
    } else if (top < kNone && top > low) {
      const double guess = lo + (U[k + 1] - low) * (hi - lo) / (top - low);
      for (const double edge : {guess * (1 - 1e-9), guess * (1 + 1e-9)}) {
        if (edge <= lo || edge >= hi) continue;
        if (!feasible(edge)) {
          hi = edge;
          break;
        }
        lo = edge;
      }
    }
    U[k] = LargestOk(lo, hi, feasible);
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
