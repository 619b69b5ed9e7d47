#include "sim/stem_pendulum.h"

#include <algorithm>
#include <cmath>

namespace pomona {
namespace {

// The z-y-x Euler angles of R = Rz(z) Ry(y) Rx(x), as (x, y, z).
Eigen::Vector3d EulerZyx(const Eigen::Matrix3d& R) {
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)), std::atan2(R(1, 0), R(0, 0))};
}

}  // namespace

Eigen::Vector3d StemPendulum::Angles(const Eigen::Quaterniond& q) const {
  return EulerZyx(R_WA.transpose() * q.toRotationMatrix() * R_FS);
}

StemPendulum::Wrench StemPendulum::Step(State& s, double dt, const Eigen::Vector3d& g) const {
  const Eigen::Matrix3d R = s.q.toRotationMatrix();
  const Eigen::Matrix3d rel = R_WA.transpose() * R * R_FS;
  const Eigen::Vector3d angle = EulerZyx(rel);
  // The relative turn's rate is x' u_x + y' u_y + z' u_z (stem frame at rest): u_z its z axis,
  // u_y that turned by z, u_x the stem's own x axis now. The spring and damper of each angle
  // push along the dual axis d_i (d_i . u_j = 1 when i = j, else 0), the torque whose power is
  // the angle's generalised force times its rate.
  const Eigen::Vector3d u_z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d u_y(-std::sin(angle.z()), std::cos(angle.z()), 0.0);
  const Eigen::Vector3d u_x = rel.col(0);
  const Eigen::Vector3d n_x = u_y.cross(u_z), n_z = u_x.cross(u_y);
  const Eigen::Vector3d d[3] = {n_x / u_x.dot(n_x), u_y, n_z / u_z.dot(n_z)};
  const Eigen::Vector3d w_A = R_WA.transpose() * s.w;
  Eigen::Vector3d spring_A = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) spring_A -= (stiffness[i] * angle[i] + damping[i] * d[i].dot(w_A)) * d[i];
  const Eigen::Vector3d spring = R_WA * spring_A;

  const Eigen::Vector3d r = -(R * offset);  // anchor to centre
  const Eigen::Vector3d v0 = s.w.cross(r);
  // Inertia about the anchor, the sphere's own plus m (|r|^2 1 - r r^T), is a 1 - m r r^T with
  // a = I0 + m |r|^2; its inverse is (1 + m r r^T / I0) / a.
  const double a = spin_inertia + mass * r.squaredNorm();
  const Eigen::Vector3d Iw = a * s.w - mass * r * r.dot(s.w);
  const Eigen::Vector3d torque = r.cross(mass * g) + spring - s.w.cross(Iw);
  s.w += dt * (torque + mass * r * r.dot(torque) / spin_inertia) / a;
  s.w *= std::pow(1.0 - angular_damping, dt);
  const double turn = s.w.norm() * dt;
  if (turn > 0.0) s.q = (Eigen::Quaterniond(Eigen::AngleAxisd(turn, s.w.normalized())) * s.q).normalized();

  Wrench out;
  out.force = mass * ((Velocity(s) - v0) / dt - g);
  out.torque = spring;
  return out;
}

}  // namespace pomona
