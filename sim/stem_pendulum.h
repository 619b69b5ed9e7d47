#pragma once

// A fruit hanging free on its stem, stepped on its own instead of in the physics engine's solver:
// a rigid sphere turning about the fixed abscission point against the stem's swing and twist
// springs and gravity. The springs act on the same angles as the engine's stem joint (z-y-x Euler
// angles of the stem frame against its rest pose; x, turned last, is the stem axis), with the same
// stiffness and damping, and the step is the same semi-implicit Euler the engine's solver takes
// (velocity from the forces at the start of the step, then the pose from the new velocity); the
// anchor holds exactly, where the solver's joint holds it to its tolerance. The world hands a
// fruit to this integrator only while nothing is near it (sim/world.cc).

#include <Eigen/Geometry>

namespace pomona {

struct StemPendulum {
  // Constants.
  double mass = 0.0;              // kg
  double spin_inertia = 0.0;      // kg m^2 about the centre (a solid sphere: 0.4 m r^2)
  Eigen::Vector3d anchor;         // the abscission point, W
  Eigen::Vector3d offset;         // from the centre to the anchor, in the fruit frame
  Eigen::Matrix3d R_FS;           // the stem frame in the fruit frame (x along the stem)
  Eigen::Matrix3d R_WA;           // the stem frame at rest, W
  Eigen::Vector3d stiffness = Eigen::Vector3d::Zero();  // N m / rad about x (twist), y, z (swing)
  Eigen::Vector3d damping = Eigen::Vector3d::Zero();    // N m s / rad, the same axes
  double angular_damping = 0.0;   // fraction of the angular velocity lost per second (the engine's)

  struct State {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // fruit frame in W
    Eigen::Vector3d w = Eigen::Vector3d::Zero();            // angular velocity, W
  };
  // The stem's wrench on the fruit over a step: force (N, W) and torque about the anchor (N m, W).
  struct Wrench {
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  };

  Eigen::Vector3d Centre(const Eigen::Quaterniond& q) const { return anchor - q * offset; }
  Eigen::Vector3d Velocity(const State& s) const { return s.w.cross(Centre(s.q) - anchor); }
  // The stem's angles (x twist, y and z swing, rad) for fruit orientation q.
  Eigen::Vector3d Angles(const Eigen::Quaterniond& q) const;
  // Advances s by dt under gravity g (m/s^2, W); returns the stem's wrench over the step.
  Wrench Step(State& s, double dt, const Eigen::Vector3d& g) const;
};

}  // namespace pomona
