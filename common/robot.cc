#include "common/robot.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pomona {

void JointTrajectory::Sample(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd) const {
  if (times.empty()) throw std::logic_error("JointTrajectory::Sample on an empty trajectory");
  if (t <= times.front()) {
    q = positions.front();
    qd = velocities.front();
    return;
  }
  if (t >= times.back()) {
    q = positions.back();
    qd = Eigen::VectorXd::Zero(q.size());
    return;
  }
  const size_t i = std::upper_bound(times.begin(), times.end(), t) - times.begin();
  const double s = (t - times[i - 1]) / (times[i] - times[i - 1]);
  q = positions[i - 1] + s * (positions[i] - positions[i - 1]);
  qd = velocities[i - 1] + s * (velocities[i] - velocities[i - 1]);
}

JointTrajectory JointTrajectory::Straight(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                          const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax,
                                          double fraction, double dt) {
  if (q0.size() != q1.size() || vmax.size() != q0.size() || amax.size() != q0.size() ||
      !(fraction > 0.0) || !(dt > 0.0)) {
    throw std::invalid_argument("JointTrajectory::Straight: sizes or limits do not match");
  }
  // One scalar profile s(t) in [0, 1] for all joints, limited by the slowest joint.
  const Eigen::VectorXd delta = q1 - q0;
  double v = 1e9, a = 1e9;
  for (int i = 0; i < delta.size(); ++i) {
    if (std::abs(delta[i]) < 1e-12) continue;
    v = std::min(v, fraction * vmax[i] / std::abs(delta[i]));
    a = std::min(a, fraction * amax[i] / std::abs(delta[i]));
  }
  JointTrajectory traj;
  if (v >= 1e9) {  // no motion
    traj.times = {0.0};
    traj.positions = {q0};
    traj.velocities = {Eigen::VectorXd::Zero(q0.size())};
    return traj;
  }
  double t_acc = v / a, total;
  if (v * t_acc >= 1.0) {  // triangular profile
    t_acc = std::sqrt(1.0 / a);
    v = a * t_acc;
    total = 2.0 * t_acc;
  } else {
    total = 2.0 * t_acc + (1.0 - v * t_acc) / v;
  }
  const int n = std::max(1, static_cast<int>(std::ceil(total / dt)));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(total, k * dt);
    double s, sd;
    if (t < t_acc) {
      s = 0.5 * a * t * t;
      sd = a * t;
    } else if (t > total - t_acc) {
      const double r = total - t;
      s = 1.0 - 0.5 * a * r * r;
      sd = a * r;
    } else {
      s = 0.5 * a * t_acc * t_acc + v * (t - t_acc);
      sd = v;
    }
    traj.times.push_back(t);
    traj.positions.push_back(q0 + std::clamp(s, 0.0, 1.0) * delta);
    traj.velocities.push_back(sd * delta);
  }
  return traj;
}

}  // namespace pomona
