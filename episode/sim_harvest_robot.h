#pragma once

// The simulated robot as the harvest loop sees it, through the Robot port: SimRobot's motions,
// gripper and cameras, each frame with D435 depth noise and, for oracle perception, the ground
// truth of the fruit it shows.

#include <cstdint>

#include "common/rng.h"
#include "common/robot.h"
#include "common/scenario.h"
#include "sim/orchard.h"
#include "sim/sim_robot.h"
#include "sim/world.h"

namespace pomona {

class SimHarvestRobot : public Robot {
 public:
  // All must outlive it; the noise stream is drawn from `seed`.
  SimHarvestRobot(SimRobot& robot, const World& world, const Orchard& orchard, const Scenario& scenario,
                  std::uint64_t seed);

  Eigen::VectorXd JointPositions() const override { return robot_.JointPositions(); }
  void Execute(const JointTrajectory& t) override { robot_.Execute(t); }
  bool ExecuteGuarded(const JointTrajectory& t, double force_n) override { return robot_.ExecuteGuarded(t, force_n); }
  void SetGripper(GripperCommand command, double settle_s) override { robot_.SetGripper(command, settle_s); }
  GraspState grasp_state() const override { return robot_.grasp_state(); }
  RgbdFrame Capture(const std::string& camera) override;

 private:
  SimRobot& robot_;
  const World& world_;
  const Orchard& orchard_;
  const Scenario& s_;
  Rng noise_;
};

}  // namespace pomona
