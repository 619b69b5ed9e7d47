#pragma once

// A physical pick with ground-truth poses and no planner (straight joint-space moves and
// straight-line Cartesian segments solved by the UR5's closed-form IK):
//   1. move to a pre-grasp pose 15 cm from the fruit along its ground-truth approach;
//   2. approach in a straight line until the fruit sits between the fingers;
//   3. close the gripper; 4. twist the wrist by 45 deg; 5. pull back 15 cm along the approach;
//   6. carry the fruit to the bin on the robot's base and open the gripper.
// Outcomes: harvested (detached and in the bin at the end); slip (the fruit slid out of the
// grasp: detached but no longer in the hand when it reached the bin, or still on the tree with
// the grip never transmitting what detaches the weakest stems of the scenario, i.e. the lower
// ends of its threshold ranges combined as in the stem's failure criterion); detach_failed (still
// on the tree although the stem carried at least that much); dropped (detached but not delivered
// otherwise: knocked off before the grasp, or released outside the bin); no_ik (a pose of the
// pick has no IK solution or a straight line cannot be followed); collision (the arm struck wood,
// posts or wires with more than kCollisionImpulse in one step before the grasp, or was blocked).

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "common/scenario.h"
#include "planning/pick_geometry.h"
#include "planning/ur5_ik.h"
#include "sim/orchard.h"
#include "sim/sim_robot.h"
#include "sim/world.h"

namespace pomona {

constexpr double kCollisionImpulse = 0.5;  // N s in one step

struct PickResult {
  int fruit_id = 0;
  std::string outcome;
  bool detached = false;
  bool in_bin = false;
  double max_branch_impulse = 0.0;  // N s
  double sim_time_s = 0.0;          // simulated time the pick took
  std::string detach_cause;         // pull | twist | bend when detached
  int fingers_in_contact = 0;       // after closing
  nlohmann::json ToJson() const;
};


// The robot's arm base pose for a scenario: on its pedestal at robot.arm_height_m.
Eigen::Isometry3d ArmBasePose(const Scenario& scenario);
// The base camera's mount as SimRobot takes it (cameras.base.mount_xyz_m).
Eigen::Vector3d MastMount(const Scenario& scenario);
// What a pick left on the tree failed at: "detach_failed" if the stem's peak load would have
// detached the scenario's weakest stems (the gripper delivered enough), else "slip".
const char* StillAttachedOutcome(const StemLoad& peak, const StemConfig& stem);
// Gives `robot` its cameras as the scenario has them, rendered by `renderer` showing `orchard`
// under the scenario's lighting.
void SetScenarioCameras(SimRobot& robot, Renderer& renderer, const Orchard& orchard, const Scenario& scenario);

// Picks fruit `index` (Orchard::fruits) with `robot` in `world`; the robot starts where it is.
// `on_phase` (optional) is called with "pre_grasp", "grasped" and "released".
PickResult OraclePick(World& world, SimRobot& robot, const Ur5Ik& ik, const Orchard& orchard,
                      const Scenario& scenario, int index,
                      const std::function<void(const std::string&)>& on_phase = {});

}  // namespace pomona
