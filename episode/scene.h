#pragma once

// One episode's scene, built from a scenario: the orchard section in the physics world, the UR5
// with its gripper on its pedestal, the mast with the base camera, and the cameras rendering
// the scene under the scenario's lighting.

#include <Eigen/Geometry>

#include "common/robot_model.h"
#include "common/scenario.h"
#include "planning/ur5_ik.h"
#include "sim/orchard.h"
#include "sim/renderer.h"
#include "sim/sim_robot.h"
#include "sim/world.h"

namespace pomona {

// The arm base pose for a scenario: on its pedestal at robot.arm_height_m, world frame.
Eigen::Isometry3d ArmBasePose(const Scenario& scenario);
// The base camera's mount as SimRobot takes it (cameras.base.mount_xyz_m).
Eigen::Vector3d MastMount(const Scenario& scenario);
// Gives `robot` its cameras as the scenario has them, rendered by `renderer` showing `orchard`
// under the scenario's lighting.
void SetScenarioCameras(SimRobot& robot, Renderer& renderer, const Orchard& orchard, const Scenario& scenario);

// The fixed model (orchard, robot description, IK, arm base, the robot's static parts) and the
// changing state (the world and the robot in it), after half a second of settling. Neither
// copyable nor movable: the world and robot refer to the members before them.
struct Scene {
  // Throws std::invalid_argument for a robot description the simulator cannot build.
  Scene(const Scenario& scenario, Orchard orchard, Renderer& renderer);
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  const Orchard orchard;
  const RobotModel model;
  const Ur5Ik ik;
  const Eigen::Isometry3d X_WB;  // the arm base in the world
  const RobotBase base;          // the pedestal, platform, bin and mast, arm base frame
  World world;
  SimRobot robot;
};

}  // namespace pomona
