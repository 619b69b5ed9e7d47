#pragma once

// The robot in the physics world: a Bullet btMultiBody built from a RobotModel (every link gets a
// collider, as joint motors need), fixed at its base, with joint damping from the model. Each
// joint has a motor constraint that acts as a PD servo at the physics rate, position and velocity
// targets from the trajectory being executed (velocity feed-forward), its impulse capped at the
// joint's torque limit times the step. The soft gripper's fingers close towards the fruit with a
// torque that makes each finger push with grip_force_n, their distal segments wrapping around.
// A static platform under the arm's pedestal and a bin on it are part of the robot's world.
//
// Contacts between any robot link and branches, spurs, posts or wires are recorded with their
// impulse (what a harvest counts as a collision); leaf contacts are counted separately.

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "common/robot.h"
#include "common/robot_model.h"
#include "common/scenario.h"
#include "sim/world.h"

namespace pomona {

class Renderer;

struct RobotContacts {
  int wood_steps = 0;            // steps with any robot-wood, post or wire contact
  double max_wood_impulse = 0.0; // N s, largest summed impulse in one step
  int leaf_steps = 0;            // steps with any robot-leaf contact
  // The hardest single robot-part contact with wood, a post or a wire: which part, what it
  // struck ("wood", "post" or "wire"), where (W), its impulse (N s) and when (simulated s).
  std::string worst_part, worst_struck;
  Eigen::Vector3d worst_point = Eigen::Vector3d::Zero();
  double worst_impulse = 0.0, worst_time_s = 0.0;
};

class SimRobot : public Robot {
 public:
  // Builds the robot in `world` (which must outlive it) with its arm base at X_WB, the arm's
  // chain from the model's root to `arm_tip` at q_home. Throws std::invalid_argument when the
  // model does not have that chain with 6 joints.
  // `camera_mount` is the base camera's position in the ground frame under the arm (the
  // scenario's cameras.base.mount_xyz_m); a mast carries it.
  SimRobot(World& world, const RobotModel& model, const Eigen::Isometry3d& X_WB,
           const GripperConfig& gripper, const Eigen::VectorXd& q_home,
           const Eigen::Vector3d& camera_mount = Eigen::Vector3d(0.0, -0.3, 1.45),
           const std::string& arm_tip = "tool0");
  ~SimRobot() override;

  // Robot port.
  Eigen::VectorXd JointPositions() const override;
  void Execute(const JointTrajectory& trajectory) override;
  bool ExecuteGuarded(const JointTrajectory& trajectory, double force_n) override;
  void SetGripper(GripperCommand command, double settle_s) override;
  GraspState grasp_state() const override;
  RgbdFrame Capture(const std::string& camera) override;

  // Starts tracking a trajectory from the current time without stepping (Execute = this plus
  // stepping to its end).
  void StartTrajectory(const JointTrajectory& trajectory);

  // Cameras for Capture ("base", "wrist" on the flange, "overview" beside the arm): a renderer
  // with the scene set (the robot is added to it), intrinsics and the base camera pose.
  void SetCameras(Renderer* renderer, const CameraIntrinsics& base, const Eigen::Isometry3d& X_WC_base,
                  const CameraIntrinsics& wrist);

  // Pose in the world of a link of the model (from the simulated joint state).
  Eigen::Isometry3d LinkPose(const std::string& link) const;
  // Arm joint velocities, rad/s.
  Eigen::VectorXd JointVelocities() const;
  const RobotContacts& contacts() const { return contacts_; }
  void ResetContacts() { contacts_ = {}; }
  // The bin's inside (and up to 9 cm over its rim), world frame.
  const Eigen::AlignedBox3d& bin() const { return bin_; }
  const KinematicChain& arm() const { return arm_; }
  const Eigen::Isometry3d& base_pose() const { return X_WB_; }

  // Called by World::Step around each physics step.
  void PreStep(double time);
  void PostStep(double time);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  World& world_;
  KinematicChain arm_;
  Eigen::Isometry3d X_WB_;
  RobotContacts contacts_;
  Eigen::AlignedBox3d bin_;
};

}  // namespace pomona
