#include "sim/stem_pendulum.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pomona {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

// A 0.2 kg, 4 cm apple on a 2 cm stem hanging straight down, its stem frame's x axis up the stem.
StemPendulum Apple() {
  StemPendulum p;
  p.mass = 0.2;
  p.spin_inertia = 0.4 * p.mass * 0.04 * 0.04;
  p.anchor = Vector3d(0.1, -0.2, 2.0);
  p.offset = Vector3d(0, 0, 0.06);
  p.R_FS = Quaterniond::FromTwoVectors(Vector3d::UnitX(), Vector3d::UnitZ()).toRotationMatrix();
  p.R_WA = p.R_FS;
  p.stiffness = Vector3d(0.5, 0.05, 0.05);
  return p;
}

const Vector3d kGravity(0, 0, -9.81);

// Kinetic energy about the anchor, gravity's and the springs' (each angle's k a^2 / 2).
double Energy(const StemPendulum& p, const StemPendulum::State& s) {
  const Vector3d r = p.Centre(s.q) - p.anchor;
  const Vector3d Iw = (p.spin_inertia + p.mass * r.squaredNorm()) * s.w - p.mass * r * r.dot(s.w);
  const Vector3d a = p.Angles(s.q);
  return 0.5 * s.w.dot(Iw) - p.mass * kGravity.dot(p.Centre(s.q)) + 0.5 * (p.stiffness.array() * a.array().square()).sum();
}

TEST(StemPendulumTest, AtRestItHangsStillAndTheStemCarriesTheWeight) {
  const StemPendulum p = Apple();
  StemPendulum::State s;
  for (int k = 0; k < 240; ++k) {
    const StemPendulum::Wrench w = p.Step(s, 1.0 / 240, kGravity);
    EXPECT_NEAR((w.force - Vector3d(0, 0, p.mass * 9.81)).norm(), 0.0, 1e-9);
    EXPECT_NEAR(w.torque.norm(), 0.0, 1e-12);
  }
  EXPECT_NEAR((p.Centre(s.q) - (p.anchor - p.offset)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(p.Angles(s.q).norm(), 0.0, 1e-12);
}

// Undamped, a swing in one plane and a twist about the stem each keep their energy over 10 s at
// 240 Hz: the springs' torques are those of their angles' potential, and the step's energy only
// wobbles, by up to about w dt / 2 (w the mode's frequency: 0.07 for the swing, 0.26 for the
// twist). The fruit never leaves the anchor.
TEST(StemPendulumTest, UndampedASwingOrATwistKeepsItsEnergyAndItsAnchor) {
  const StemPendulum p = Apple();
  const double e_rest = Energy(p, StemPendulum::State());
  StemPendulum::State swing, twist;
  swing.q = Quaterniond(Eigen::AngleAxisd(M_PI / 6, Vector3d::UnitX()));
  twist.w = Vector3d(0, 0, 5.0);
  for (StemPendulum::State s : {swing, twist}) {
    const double e0 = Energy(p, s) - e_rest;
    double lo = e0, hi = e0;
    for (int k = 0; k < 2400; ++k) {
      p.Step(s, 1.0 / 240, kGravity);
      EXPECT_NEAR((p.Centre(s.q) - p.anchor).norm(), p.offset.norm(), 1e-12);
      lo = std::min(lo, Energy(p, s) - e_rest);
      hi = std::max(hi, Energy(p, s) - e_rest);
    }
    EXPECT_NEAR(Energy(p, s) - e_rest, e0, 0.05 * e0);
    EXPECT_GT(lo, 0.85 * e0);
    EXPECT_LT(hi, 1.15 * e0);
  }
}

// A swing out of the stem frame's planes, spinning about the stem, couples swing and twist
// (Euler angles); with the stem's critical twist damping (and none on the swing) its energy never
// rises past the step's wobble, ends lower, and the 240 Hz step ends within 2 % of one ten times
// finer.
TEST(StemPendulumTest, ASwingThatTwistsOnlyLosesEnergyAndConverges) {
  StemPendulum p = Apple();
  p.damping.x() = 2.0 * std::sqrt(p.stiffness.x() * p.spin_inertia);
  const double e_rest = Energy(p, StemPendulum::State());
  auto run = [&](int rate) {
    StemPendulum::State s;
    s.q = Quaterniond(Eigen::AngleAxisd(M_PI / 6, Vector3d(1, 1, 0).normalized()));
    s.w = 5.0 * (s.q * Vector3d::UnitZ());
    const double e0 = Energy(p, s) - e_rest;
    double hi = e0;
    for (int k = 0; k < 10 * rate; ++k) {
      p.Step(s, 1.0 / rate, kGravity);
      hi = std::max(hi, Energy(p, s) - e_rest);
    }
    EXPECT_LT(hi, 1.05 * e0) << rate << " Hz";
    EXPECT_LT(Energy(p, s) - e_rest, 0.95 * e0) << rate << " Hz";
    return Energy(p, s) - e_rest;
  };
  const double coarse = run(240), fine = run(2400);
  EXPECT_NEAR(coarse, fine, 0.02 * fine);
}

// Damped at half of critical, a swing decays to under 1 % of its amplitude within 1 s.
TEST(StemPendulumTest, DampedTheSwingDiesDown) {
  StemPendulum p = Apple();
  const double l = p.offset.norm(), inertia = p.spin_inertia + p.mass * l * l;
  const double restoring = p.stiffness.y() + p.mass * 9.81 * l;
  p.damping = Vector3d(0.0, 1.0, 1.0) * std::sqrt(restoring * inertia);
  StemPendulum::State s;
  s.q = Quaterniond(Eigen::AngleAxisd(0.3, Vector3d::UnitX()));
  for (int k = 0; k < 240; ++k) p.Step(s, 1.0 / 240, kGravity);
  EXPECT_LT(p.Angles(s.q).cwiseAbs().maxCoeff(), 0.003);
}

}  // namespace
}  // namespace pomona
