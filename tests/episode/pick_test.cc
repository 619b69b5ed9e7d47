#include "episode/pick.h"

#include <gtest/gtest.h>

#include "common/rng.h"
#include "episode/judge.h"
#include "sim/renderer.h"

namespace pomona {
namespace {

using Eigen::Vector3d;

// One fruit hanging in the clear below a horizontal branch in front of the robot, its size and
// stem drawn from the scenario's ranges with `seed`.
Orchard FreeHangingFruit(const Scenario& s, std::uint64_t seed) {
  Rng rng(seed, "pick_test");
  Orchard o;
  o.seed = seed;
  o.trees.push_back({0, Vector3d(0, 0.3, 0), 2.0});
  o.branches.push_back({Vector3d(-0.8, -0.15, 1.62), Vector3d(0.8, -0.15, 1.62), 0.015, 0.01, 0});
  Fruit f;
  f.id = 1;
  f.radius = 0.5 * rng.Uniform(s.orchard.fruit.diameter_m.lo, s.orchard.fruit.diameter_m.hi);
  f.mass = s.orchard.fruit.density_kg_m3 * 4.0 / 3.0 * M_PI * std::pow(f.radius, 3);
  f.stem_length = rng.Uniform(s.orchard.stem.length_m.lo, s.orchard.stem.length_m.hi);
  f.stem_anchor = Vector3d(rng.Uniform(-0.15, 0.15), -0.15, 1.60);
  f.centre = f.stem_anchor - Vector3d(0, 0, f.stem_length + f.radius);
  f.pull_threshold_n = rng.Uniform(s.orchard.stem.pull_threshold_n.lo, s.orchard.stem.pull_threshold_n.hi);
  f.twist_threshold_nm =
      rng.Uniform(s.orchard.stem.twist_threshold_nm.lo, s.orchard.stem.twist_threshold_nm.hi);
  f.bend_threshold_nm = rng.Uniform(s.orchard.stem.bend_threshold_nm.lo, s.orchard.stem.bend_threshold_nm.hi);
  f.colour = Eigen::Vector3f(0.6f, 0.1f, 0.1f);
  o.fruits.push_back(f);
  return o;
}

// The harvest's planned pick of that fruit, ground-truth perception, one base-camera view.
class PlannedPickTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = ParseScenario("robot: {x_m: 0, row_distance_m: 0.75, arm_height_m: 1.2}", "test");
    scenario_.perception.kind = PerceptionKind::kOracle;
    scenario_.strategy.kind = StrategyKind::kGlobal;
  }
  PickResult Pick(const Orchard& o, const GripperConfig& gripper) {
    Scenario s = scenario_;
    s.gripper = gripper;
    const PickRun run = PlannedPick(s, o, {0}, renderer_);
    EXPECT_EQ(run.fruit.size(), 1u);
    return run.fruit.at(0);
  }
  Scenario scenario_;
  Renderer renderer_;
};

TEST_F(PlannedPickTest, NineOfTenFreeHangingFruitReachTheBin) {
  int harvested = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const PickResult r = Pick(FreeHangingFruit(scenario_, seed), scenario_.gripper);
    harvested += r.outcome == FruitOutcome::kHarvested && r.detached && r.in_bin;
    EXPECT_LT(r.max_branch_impulse, kCollisionImpulse) << "seed " << seed;
    EXPECT_GT(r.phase_s.at("transit"), 0.0) << r.ToJson().dump();
    RecordProperty("seed_" + std::to_string(seed), ToString(r.outcome));
  }
  EXPECT_GE(harvested, 9);
}

TEST_F(PlannedPickTest, SlipperyPadsSlip) {
  GripperConfig slippery = scenario_.gripper;
  slippery.pad_friction = 0.01;
  const PickResult r = Pick(FreeHangingFruit(scenario_, 3), slippery);
  EXPECT_EQ(r.outcome, FruitOutcome::kSlip) << r.ToJson().dump();
  EXPECT_FALSE(r.in_bin);
}

TEST_F(PlannedPickTest, AStemStrongerThanTheGripIsAFailedDetachment) {
  Orchard o = FreeHangingFruit(scenario_, 4);
  o.fruits[0].pull_threshold_n = 5000.0;
  o.fruits[0].twist_threshold_nm = 500.0;
  o.fruits[0].bend_threshold_nm = 500.0;
  const PickResult r = Pick(o, scenario_.gripper);
  EXPECT_EQ(r.outcome, FruitOutcome::kDetachFailed) << r.ToJson().dump();
  EXPECT_FALSE(r.detached);
}

TEST_F(PlannedPickTest, PickIsDeterministic) {
  const Orchard o = FreeHangingFruit(scenario_, 5);
  const PickResult a = Pick(o, scenario_.gripper), b = Pick(o, scenario_.gripper);
  EXPECT_EQ(a.ToJson().dump(), b.ToJson().dump());
}

}  // namespace
}  // namespace pomona
