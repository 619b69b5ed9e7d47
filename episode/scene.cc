#include "episode/scene.h"

#include "planning/pick_geometry.h"
#include "planning/urdf_loader.h"
#include "sim/camera_rig.h"

namespace pomona {

Eigen::Isometry3d ArmBasePose(const Scenario& s) {
  Eigen::Isometry3d X = RobotBasePose(s);
  X.translation().z() = s.robot.arm_height_m;
  return X;
}

Eigen::Vector3d MastMount(const Scenario& s) {
  const auto& m = s.cameras.base.mount_xyz_m;
  return Eigen::Vector3d(m[0], m[1], m[2]);
}

void SetScenarioCameras(SimRobot& robot, Renderer& renderer, const Orchard& orchard, const Scenario& s) {
  renderer.SetScene(orchard);
  SetScenarioLook(renderer, s, orchard);
  robot.SetCameras(&renderer, IntrinsicsOf(s.cameras.base), BaseCameraPose(s), IntrinsicsOf(s.cameras.wrist));
}

Scene::Scene(const Scenario& s, Orchard o, Renderer& renderer)
    : orchard(std::move(o)),
      model(LoadUrdfFile(Ur5UrdfPath())),
      X_WB(ArmBasePose(s)),
      base(RobotBaseShapes(X_WB.translation().z(), MastMount(s))),
      world(orchard, s.physics),
      robot(world, model, X_WB, s.gripper, HomeConfiguration(ik), MastMount(s)) {
  world.Step(static_cast<int>(0.5 * s.physics.rate_hz));
  SetScenarioCameras(robot, renderer, orchard, s);
}

}  // namespace pomona
