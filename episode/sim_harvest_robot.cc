#include "episode/sim_harvest_robot.h"

#include "common/profile.h"
#include "sim/d435_noise.h"
#include "sim/labels.h"

namespace pomona {

SimHarvestRobot::SimHarvestRobot(SimRobot& robot, const World& world, const Orchard& orchard, const Scenario& s,
                                 std::uint64_t seed)
    : robot_(robot), world_(world), orchard_(orchard), s_(s), noise_(seed, "harvest_sensor") {}

RgbdFrame SimHarvestRobot::Capture(const std::string& camera) {
  RgbdFrame frame = robot_.Capture(camera);
  if (s_.perception.kind == PerceptionKind::kOracle) {
    std::vector<Eigen::Vector3d> centres;
    for (int i = 0; i < world_.fruit_count(); ++i) centres.push_back(world_.FruitPosition(i));
    for (const FruitLabel& l : LabelFrame(frame, orchard_, centres)) {
      frame.truth.push_back({l.id, l.centre_W, orchard_.fruits[l.id - 1].radius, l.grasp.approach_W});
    }
  }
  const ScopedStage stage(Stage::kNoise);
  frame.depth = ApplyD435Noise(frame, s_.sensor, noise_);
  return frame;
}

}  // namespace pomona
