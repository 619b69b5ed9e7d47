#include "tools/oracle_pick.h"

#include <cmath>

#include "sim/camera_rig.h"
#include "sim/labels.h"
#include "sim/renderer.h"

namespace pomona {
namespace {

constexpr double kTwistAngle = M_PI / 4.0;  // rad the wrist turns before the pull

constexpr double kCartesianSpeed = 0.1;  // m/s on straight-line segments

Eigen::VectorXd Vec(const Vector6d& v) { return Eigen::VectorXd(v); }
Vector6d Vec6(const Eigen::VectorXd& v) { return Vector6d(v); }

}  // namespace

namespace {

// Joint waypoints evenly spaced in time into a trajectory (velocities by central differences).
JointTrajectory FromWaypoints(const std::vector<Eigen::VectorXd>& q, double duration) {
  JointTrajectory t;
  const double dt = duration / std::max<size_t>(1, q.size() - 1);
  for (size_t k = 0; k < q.size(); ++k) {
    t.times.push_back(k * dt);
    t.positions.push_back(q[k]);
    const size_t a = k == 0 ? 0 : k - 1, b = std::min(q.size() - 1, k + 1);
    t.velocities.push_back(b > a ? Eigen::VectorXd((q[b] - q[a]) / ((b - a) * dt))
                                 : Eigen::VectorXd::Zero(q[k].size()));
  }
  t.velocities.back().setZero();
  return t;
}

Eigen::VectorXd SpeedLimits(const SimRobot& robot) {
  Eigen::VectorXd v(6);
  for (int k = 0; k < 6; ++k) v[k] = robot.arm().joints[robot.arm().moving[k]]->velocity;
  return v;
}

bool MoveTo(SimRobot& robot, const Eigen::VectorXd& goal, double dt) {
  const Eigen::VectorXd v = SpeedLimits(robot);
  robot.Execute(JointTrajectory::Straight(robot.JointPositions(), goal, v, v, 0.5, dt));
  return (robot.JointPositions() - goal).cwiseAbs().maxCoeff() < 0.05;
}

// A straight line of the flange from its current pose to `goal` (world frame), solved by IK
// with joint continuity; false when a point has no solution or the joints would jump.
bool LinearMove(SimRobot& robot, const Ur5Ik& ik, const Eigen::Isometry3d& from,
                const Eigen::Isometry3d& goal) {
  const double length = (goal.translation() - from.translation()).norm();
  const int n = std::max(2, static_cast<int>(std::ceil(length / 0.01)));
  const Eigen::Isometry3d X_BW = robot.base_pose().inverse();
  const StraightLineIk line =
      SolveStraightLine(ik, Vec6(robot.JointPositions()), X_BW * from, X_BW * goal, n, 0.3);
  if (line.failure != StraightLineIk::Failure::kNone) return false;
  std::vector<Eigen::VectorXd> path(line.path.begin(), line.path.end());
  robot.Execute(FromWaypoints(path, std::max(0.5, length / kCartesianSpeed)));
  return true;
}

}  // namespace

nlohmann::json PickResult::ToJson() const {
  return {{"fruit", fruit_id},
          {"outcome", outcome},
          {"detached", detached},
          {"in_bin", in_bin},
          {"max_branch_impulse", max_branch_impulse},
          {"sim_time_s", sim_time_s},
          {"detach_cause", detach_cause},
          {"fingers_in_contact", fingers_in_contact}};
}

Eigen::Isometry3d ArmBasePose(const Scenario& s) {
  Eigen::Isometry3d X = RobotBasePose(s.robot);
  X.translation().z() = s.robot.arm_height_m;
  return X;
}

const char* StillAttachedOutcome(const StemLoad& peak, const StemConfig& st) {
  const double pull = std::max(0.0, peak.tension_n) / st.pull_threshold_n.lo;
  const double twist = peak.twist_nm / st.twist_threshold_nm.lo;
  const double bend = peak.bend_nm / st.bend_threshold_nm.lo;
  return pull * pull + twist * twist + bend * bend >= 1.0 ? "detach_failed" : "slip";
}

void SetScenarioCameras(SimRobot& robot, Renderer& renderer, const Orchard& orchard, const Scenario& s) {
  renderer.SetScene(orchard);
  renderer.SetLighting(MakeLighting(s.render));
  robot.SetCameras(&renderer, IntrinsicsOf(s.cameras.base), BaseCameraPose(s), IntrinsicsOf(s.cameras.wrist));
}

Eigen::Vector3d MastMount(const Scenario& s) {
  const auto& m = s.cameras.base.mount_xyz_m;
  return Eigen::Vector3d(m[0], m[1], m[2]);
}

PickResult OraclePick(World& world, SimRobot& robot, const Ur5Ik& ik, const Orchard& orchard,
                      const Scenario& s, int index,
                      const std::function<void(const std::string&)>& on_phase) {
  auto phase = [&](const char* name) {
    if (on_phase) on_phase(name);
  };
  const Fruit& f = orchard.fruits.at(index);
  PickResult r;
  r.fruit_id = f.id;
  const double t0 = world.time();
  const double dt = world.dt();
  robot.ResetContacts();
  auto finish = [&](const std::string& outcome) {
    r.outcome = outcome;
    r.detached = !world.IsAttached(index);
    r.in_bin = robot.bin().contains(world.FruitPosition(index));
    r.max_branch_impulse = robot.contacts().max_wood_impulse;
    r.sim_time_s = world.time() - t0;
    for (const Detachment& d : world.detachments()) {
      if (d.fruit == index) r.detach_cause = d.cause;
    }
    return r;
  };
  if (!world.IsAttached(index)) return finish("dropped");

  // Ground truth: where the fruit is now and the clearest approach from the base camera's side.
  const Eigen::Vector3d centre = world.FruitPosition(index);
  const GraspLabel grasp = GroundTruthGrasp(orchard, centre, f.radius, BaseCameraPose(s));
  const Eigen::Vector3d a = grasp.approach_world;
  const PickPoses poses = PickPosesFor(centre, a, f.radius, 0.0);  // no planner: no allowed regions
  const Eigen::Isometry3d& grasp_pose = poses.grasp;
  const Eigen::Isometry3d& pre_grasp = poses.pre_grasp;
  const Eigen::Isometry3d X_BW = robot.base_pose().inverse();
  const std::vector<Vector6d> pre = ik.Solve(X_BW * pre_grasp, Vec6(robot.JointPositions()));
  if (pre.empty()) return finish("no_ik");

  // 1. - 2. Pre-grasp, then the straight approach.
  robot.SetGripper(GripperCommand::kOpen, 0.2);
  if (!MoveTo(robot, Vec(pre[0]), dt)) return finish("collision");
  phase("pre_grasp");
  if (!LinearMove(robot, ik, robot.LinkPose("tool0"), grasp_pose)) return finish("no_ik");
  if (robot.contacts().max_wood_impulse > kCollisionImpulse) return finish("collision");

  // 3. Grasp, 4. twist, 5. pull back.
  robot.SetGripper(GripperCommand::kClose, 0.8);
  r.fingers_in_contact = robot.grasp_state().fingers_in_contact;
  phase("grasped");
  Eigen::VectorXd twisted = robot.JointPositions();
  twisted[5] += kTwistAngle;
  robot.Execute(FromWaypoints({robot.JointPositions(), twisted}, 1.0));
  const Eigen::Isometry3d here = robot.LinkPose("tool0");
  Eigen::Isometry3d back = here;
  back.translation() -= a * kPreGraspDistance;
  LinearMove(robot, ik, here, back);

  if (world.IsAttached(index)) {
    const char* outcome = StillAttachedOutcome(world.stem_peak(index), s.orchard.stem);
    robot.SetGripper(GripperCommand::kRelease, 0.3);
    MoveTo(robot, Vec(HomeConfiguration(ik)), dt);
    return finish(outcome);
  }

  // 6. To the bin: home, then over the bin pointing down, release.
  MoveTo(robot, Vec(HomeConfiguration(ik)), dt);
  const Eigen::Vector3d over_bin = robot.bin().center() + Eigen::Vector3d(0, 0, 0.25);
  const std::vector<Vector6d> drop =
      ik.Solve(X_BW * GraspToolPose(over_bin, -Eigen::Vector3d::UnitZ()), Vec6(robot.JointPositions()));
  if (!drop.empty()) MoveTo(robot, Vec(drop[0]), dt);
  // Still in the hand at the release? A fruit that slid out on the way was a slip.
  const bool in_hand = (robot.LinkPose("gripper_palm").inverse() * world.FruitPosition(index))
                           .norm() < f.radius + 0.06;
  robot.SetGripper(GripperCommand::kRelease, 1.0);
  world.Step(static_cast<int>(1.0 / dt));
  phase("released");
  MoveTo(robot, Vec(HomeConfiguration(ik)), dt);
  if (robot.bin().contains(world.FruitPosition(index))) return finish("harvested");
  return finish(!in_hand && r.fingers_in_contact >= 2 ? "slip" : "dropped");
}

}  // namespace pomona
