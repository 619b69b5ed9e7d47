#pragma once

// Closed-form inverse kinematics of the UR5 (Hawkins 2013 approach: the wrist centre fixes q1,
// the flange height in the shoulder frame fixes q5, the orientation q6 and q2 + q3 + q4, a planar
// two-link problem q2 and q3). Up to 8 solutions: shoulder left/right x wrist up/down x elbow
// up/down. When sin(q5) = 0 the wrist is singular: q6 is free and is taken from the seed.
//
// Frames: B is the arm's base_link (z up along joint 1), T the tool flange (tool0). Angles in
// radians; q is the 6 joint angles of joints 1 - 6.

#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <vector>

namespace pomona {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct Ur5Dh {
  // UR5 CB3 (FACTS: UR5), metres.
  double d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823;
};

class Ur5Ik {
 public:
  // lower / upper: joint limits (the UR5: +-2 pi, the elbow +-pi).
  explicit Ur5Ik(Ur5Dh dh = {}, Vector6d lower = DefaultLower(), Vector6d upper = DefaultUpper());

  // Flange pose X_BT for joint angles q (the DH model).
  Eigen::Isometry3d Forward(const Vector6d& q) const;

  // All solutions for the flange pose X_BT within the joint limits, each joint taken as the
  // 2 pi-equivalent nearest the seed's value, ordered by joint-space distance from `seed`.
  // Empty when the pose is out of reach.
  std::vector<Vector6d> Solve(const Eigen::Isometry3d& X_BT, const Vector6d& seed) const;

  static Vector6d DefaultLower();
  static Vector6d DefaultUpper();
  const Ur5Dh& dh() const { return dh_; }

 private:
  Ur5Dh dh_;
  Vector6d lower_, upper_;
};

// Joint waypoints for the flange moving in a straight line from X_from to X_to (base frame,
// orientation slerped) in `steps` equal steps, each the IK solution nearest the previous one.
// It stops at the first point without a solution, where a joint would move more than
// `max_jump` rad, or whose step `accept(previous, next)` (if given) rejects.
struct StraightLineIk {
  enum class Failure { kNone, kNoIk, kJump, kRejected };
  std::vector<Vector6d> path;      // from `start` up to the last point reached
  Failure failure = Failure::kNone;
  double failed_at_m = 0.0;        // distance along the line of the failing point
};
StraightLineIk SolveStraightLine(
    const Ur5Ik& ik, const Vector6d& start, const Eigen::Isometry3d& X_from,
    const Eigen::Isometry3d& X_to, int steps, double max_jump,
    const std::function<bool(const Vector6d&, const Vector6d&)>& accept = {});

}  // namespace pomona
