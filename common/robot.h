#pragma once

// The Robot port: what the harvest loop may ask of a robot, simulated (sim/sim_robot.h) or real.
// Perception and planning see the robot only through this interface.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/rgbd_frame.h"

namespace pomona {

// Time-stamped joint-space waypoints; positions in rad, velocities in rad/s, times in s from the
// start (strictly increasing, the first 0).
struct JointTrajectory {
  std::vector<double> times;
  std::vector<Eigen::VectorXd> positions;
  std::vector<Eigen::VectorXd> velocities;

  double duration() const { return times.empty() ? 0.0 : times.back(); }
  // Linear interpolation of the positions (velocities interpolated likewise); clamps outside.
  void Sample(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd) const;
  // A straight joint-space move from q0 to q1 with a trapezoidal speed profile at `speed_fraction`
  // of the per-joint speed limits `vmax` and accelerations `amax`, sampled every `dt` s.
  static JointTrajectory Straight(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                  const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax,
                                  double speed_fraction, double dt);
};

struct GraspState {
  int fingers_in_contact = 0;  // fingers touching the fruit held (or any fruit)
  int fruit = -1;              // index of the fruit in the hand, -1 if none
  bool holding = false;        // at least two fingers on one fruit with the gripper closed
  bool slipping = false;       // that fruit moves relative to the palm
};

// kOpen: the fingers at gripper.open_angle_rad (the width the planner checks an approach with);
// kClose: each finger pushes until it stalls at its force limit; kRelease: the fingers as far
// open as they go (gripper.release_angle_rad), to let go of a fruit.
enum class GripperCommand { kOpen, kClose, kRelease };

class Robot {
 public:
  virtual ~Robot() = default;
  // Joint positions of the arm, rad.
  virtual Eigen::VectorXd JointPositions() const = 0;
  // Runs the trajectory to its end (blocking), then holds its last point.
  virtual void Execute(const JointTrajectory& trajectory) = 0;
  // Runs the trajectory as Execute does, but stops and holds where the arm is as soon as rigid
  // contact (wood, a post, a wire; not leaves or fruit) pushes on the arm or gripper with more
  // than `force_n` (a protective stop); returns false when it stopped. A robot that senses no
  // contact runs it unguarded.
  virtual bool ExecuteGuarded(const JointTrajectory& trajectory, double force_n) {
    (void)force_n;
    Execute(trajectory);
    return true;
  }
  // Sets the gripper and waits `settle_s` seconds.
  virtual void SetGripper(GripperCommand command, double settle_s) = 0;
  virtual GraspState grasp_state() const = 0;
  // A frame from a named camera ("base", "wrist").
  virtual RgbdFrame Capture(const std::string& camera) = 0;
};

}  // namespace pomona
