#include <gtest/gtest.h>

#include "common/scenario.h"

namespace pomona {
namespace {

std::string ErrorOf(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    ParseScenario(yaml, "test.yaml", sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioTest, EmptyFileGivesDefaults) {
  const Scenario dut = ParseScenario("", "empty.yaml");
  EXPECT_EQ(dut.seed, 1u);
  EXPECT_EQ(dut.orchard.architecture, "tall_spindle");
  EXPECT_DOUBLE_EQ(dut.physics.rate_hz, 240.0);
  EXPECT_DOUBLE_EQ(dut.orchard.stem.pull_threshold_n.lo, 28.0);
  EXPECT_DOUBLE_EQ(dut.orchard.stem.pull_threshold_n.hi, 47.0);
}

TEST(ScenarioTest, ReadsNestedValues) {
  const Scenario dut = ParseScenario(
      "seed: 42\norchard: {trees: 3, fruit: {per_tree: 12, diameter_m: [0.06, 0.07]}}\n"
      "planner: {name: RRTstar}\n",
      "x.yaml");
  EXPECT_EQ(dut.seed, 42u);
  EXPECT_EQ(dut.orchard.trees, 3);
  EXPECT_EQ(dut.orchard.fruit.per_tree, 12);
  EXPECT_DOUBLE_EQ(dut.orchard.fruit.diameter_m.lo, 0.06);
  EXPECT_EQ(dut.planner.name, "RRTstar");
}

TEST(ScenarioTest, UnknownKeyNamesFileAndPath) {
  EXPECT_EQ(ErrorOf("orchard:\n  fruit:\n    per_tre: 3\n").rfind(
                "test.yaml: orchard.fruit.per_tre: unknown key", 0),
            0u);
  EXPECT_NE(ErrorOf("sed: 3\n").find("sed: unknown key"), std::string::npos);
}

TEST(ScenarioTest, OutOfRangeNamesValueAndRange) {
  EXPECT_EQ(ErrorOf("orchard: {fruit: {per_tree: -3}}"),
            "test.yaml: orchard.fruit.per_tree: -3 is out of range [0, 1000]");
  EXPECT_EQ(ErrorOf("map: {resolution: 2}"),
            "test.yaml: map.resolution: 2 is out of range [0.005, 0.5]");
}

TEST(ScenarioTest, WrongTypesAreNamed) {
  EXPECT_EQ(ErrorOf("orchard: {spacing_m: wide}"),
            "test.yaml: orchard.spacing_m: 'wide' is not a number");
  EXPECT_EQ(ErrorOf("orchard: {trees: 2.5}"), "test.yaml: orchard.trees: '2.5' is not an integer");
  EXPECT_EQ(ErrorOf("seed: -4"), "test.yaml: seed: '-4' is not a non-negative integer");
  EXPECT_EQ(ErrorOf("physics: {sleeping: maybe}"),
            "test.yaml: physics.sleeping: 'maybe' is not true or false");
  EXPECT_EQ(ErrorOf("orchard: {fruit: 3}"), "test.yaml: orchard.fruit: '3' must be a mapping of keys");
  EXPECT_EQ(ErrorOf("orchard: {stem: {length_m: [0.04, 0.01]}}"),
            "test.yaml: orchard.stem.length_m: '[0.04, 0.01]' has lo > hi");
}

TEST(ScenarioTest, ChoicesAreChecked) {
  EXPECT_NE(ErrorOf("strategy: {kind: greedy}")
                .find("strategy.kind: 'greedy' is not one of: global, local, global_to_local"),
            std::string::npos);
  EXPECT_NE(ErrorOf("orchard: {architecture: bush}").find("orchard.architecture"),
            std::string::npos);
}

TEST(ScenarioTest, CrossFieldRules) {
  EXPECT_NE(ErrorOf("orchard: {tree: {laterals_min: 9, laterals_max: 3}}")
                .find("laterals_min (9) exceeds orchard.tree.laterals_max (3)"),
            std::string::npos);
}

TEST(ScenarioTest, OverridesApplyAndAreValidated) {
  const Scenario dut = ParseScenario("orchard: {trees: 2}", "x.yaml",
                                     {"orchard.trees=5", "planner.name=PRM",
                                      "orchard.fruit.diameter_m=[0.07, 0.08]", "seed=9"});
  EXPECT_EQ(dut.orchard.trees, 5);
  EXPECT_EQ(dut.planner.name, "PRM");
  EXPECT_DOUBLE_EQ(dut.orchard.fruit.diameter_m.hi, 0.08);
  EXPECT_EQ(dut.seed, 9u);
  EXPECT_EQ(ErrorOf("", {"orchard.trees=many"}),
            "--set orchard.trees=many: orchard.trees: 'many' is not an integer");
  EXPECT_EQ(ErrorOf("", {"orchard.tres=3"}).rfind("--set orchard.tres=3: orchard.tres: unknown key", 0),
            0u);
  EXPECT_EQ(ErrorOf("", {"noequals"}), "--set noequals: expected key.path=value");
  EXPECT_EQ(ErrorOf("", {"seed="}), "--set seed=: empty value");
}

TEST(ScenarioTest, MalformedYamlIsNamed) {
  EXPECT_EQ(ErrorOf("orchard: {trees: [1, 2").rfind("test.yaml: not valid YAML", 0), 0u);
  EXPECT_EQ(ErrorOf("- 1\n- 2\n"), "test.yaml: the file must hold a mapping of keys");
}

TEST(ScenarioTest, DumpRoundTrips) {
  Scenario a = ParseScenario("seed: 5\norchard: {trees: 4, trellis: {wire_heights_m: [1, 2]}}",
                             "a.yaml");
  const std::string text = DumpScenario(a);
  const Scenario b = ParseScenario(text, "dump");
  EXPECT_EQ(DumpScenario(b), text);
  EXPECT_EQ(b.orchard.trellis.wire_heights_m, (std::vector<double>{1.0, 2.0}));
}

TEST(ScenarioTest, MissingFileIsAConfigError) {
  EXPECT_THROW(LoadScenario("/nonexistent/scenario.yaml"), ConfigError);
}

}  // namespace
}  // namespace pomona

namespace pomona {
namespace {

TEST(ScenarioTest, TheArmStandsRowDistanceFromTheNearFaceOfTheRowAtItsHeight) {
  // Upright trees: the near face is the trunk line.
  const Scenario upright = ParseScenario("robot: {row_distance_m: 0.8, arm_height_m: 1.3}", "test");
  EXPECT_DOUBLE_EQ(ArmDistanceFromTrunks(upright), 0.8);
  // A 15 deg V-trellis: the near wall at 1.3 m lies 1.3 tan 15 deg = 0.348 m nearer the robot.
  const Scenario v = ParseScenario(
      "orchard: {architecture: v_trellis, trellis: {v_angle_deg: 15}}\nrobot: {row_distance_m: 0.8, arm_height_m: 1.3}",
      "test");
  EXPECT_NEAR(ArmDistanceFromTrunks(v), 0.8 + 0.34833, 1e-4);
}

}  // namespace
}  // namespace pomona
