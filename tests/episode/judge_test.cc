#include "episode/judge.h"

#include <gtest/gtest.h>

namespace pomona {
namespace {

// Fruit 0 is judged; fruit 1 is another the arm picked. Stems: the scenario's default ranges.
class JudgeTest : public ::testing::Test {
 protected:
  Judgement Judge(bool detected = true, bool timed_out = false) {
    return JudgeFruit(0, end_, detected, timed_out, log_, detachments_, {7, 8}, stem_);
  }
  FruitPicks& Picks() { return log_.fruit[0]; }
  FruitEnd end_;
  PickLog log_;
  std::vector<Detachment> detachments_;
  StemConfig stem_;
};

TEST_F(JudgeTest, AnExecutedPickThatEndsInTheBinIsHarvestedWithItsCycle) {
  Picks().executed = true;
  Picks().cycle_time_s = 6.5;
  end_.in_bin = true;
  end_.attached = false;
  const Judgement dut = Judge();
  EXPECT_EQ(dut.outcome, FruitOutcome::kHarvested);
  EXPECT_DOUBLE_EQ(dut.cycle_time_s, 6.5);
}

TEST_F(JudgeTest, AStrikeOnWoodIsACollisionEvenInTheBin) {
  Picks().executed = Picks().collided = true;
  Picks().collision = "wrist_3_link struck wood";
  end_.in_bin = true;
  const Judgement dut = Judge();
  EXPECT_EQ(dut.outcome, FruitOutcome::kCollision);
  EXPECT_EQ(dut.detail, "wrist_3_link struck wood");
}

TEST_F(JudgeTest, DetachedButNotDeliveredIsDroppedWhenHeldElseASlip) {
  Picks().executed = true;
  end_.attached = false;
  end_.position_W = Eigen::Vector3d(0.1, -0.2, 0.05);
  Picks().held = true;
  Judgement dut = Judge();
  EXPECT_EQ(dut.outcome, FruitOutcome::kDropped);
  EXPECT_NE(dut.detail.find("held over the bin"), std::string::npos);
  EXPECT_NE(dut.detail.find("(0.10, -0.20, 0.05) m"), std::string::npos) << dut.detail;
  Picks().held = false;
  dut = Judge();
  EXPECT_EQ(dut.outcome, FruitOutcome::kSlip);
  EXPECT_NE(dut.detail.find("not with the gripper"), std::string::npos);
}

TEST_F(JudgeTest, StillOnTheTreeIsADetachFailureOnlyWhenTheStemCarriedEnough) {
  Picks().executed = true;
  // Each threshold's lower end alone, and then half of it on all three (0.75 < 1).
  end_.stem_peak.tension_n = stem_.pull_threshold_n.lo;
  EXPECT_EQ(Judge().outcome, FruitOutcome::kDetachFailed);
  end_.stem_peak = {0.5 * stem_.pull_threshold_n.lo, 0.5 * stem_.twist_threshold_nm.lo,
                    0.5 * stem_.bend_threshold_nm.lo, 0.0};
  EXPECT_EQ(Judge().outcome, FruitOutcome::kSlip);
  // Compression (negative tension) does not count as pull.
  end_.stem_peak = {-10.0 * stem_.pull_threshold_n.lo, 0.0, 0.0, 0.0};
  EXPECT_EQ(Judge().outcome, FruitOutcome::kSlip);
}

TEST_F(JudgeTest, AFruitKnockedOffNamesThePickItFellDuringAndTheLoad) {
  end_.attached = false;
  log_.intervals = {{10.0, 20.0, 1}, {20.0, 30.0, -1}};
  detachments_ = {{0, 15.0, {3.0, 0.01, 0.2, 1.2}, "bend"}};
  Judgement dut = Judge();
  EXPECT_EQ(dut.outcome, FruitOutcome::kDropped);
  EXPECT_EQ(dut.detail, "knocked off during the pick of fruit 8 (bend: 3.0 N pull, 0.010 N m twist, 0.200 N m bend)");
  detachments_[0].time_s = 25.0;
  EXPECT_EQ(Judge().detail.rfind("knocked off during a pick (", 0), 0u);
  detachments_[0].time_s = 35.0;
  EXPECT_EQ(Judge().detail.rfind("fell while the arm moved between picks", 0), 0u);
  detachments_[0].time_s = 5.0;  // before the first pick: during the views
  EXPECT_EQ(Judge().detail.rfind("fell while the arm took its views, before the first pick (", 0), 0u);
}

TEST_F(JudgeTest, UntouchedFruitAreNotDetectedTimedOutOrThePlanningFailure) {
  EXPECT_EQ(Judge(false).outcome, FruitOutcome::kNotDetected);
  EXPECT_EQ(Judge(true, true).outcome, FruitOutcome::kTimeout);
  EXPECT_EQ(Judge().outcome, FruitOutcome::kNoIk);  // detected, never tried: beyond reach
  Picks().planning_failure = FruitOutcome::kNoPath;
  EXPECT_EQ(Judge().outcome, FruitOutcome::kNoPath);
  Picks().planning_failure = FruitOutcome::kNotDetected;  // the close view found its place empty
  EXPECT_EQ(Judge().outcome, FruitOutcome::kNotDetected);
}

TEST(OutcomeNamesTest, EveryOutcomeAndStatusReadsBackFromItsName) {
  for (FruitOutcome o : EnumValues<FruitOutcome>()) {
    FruitOutcome back = o == FruitOutcome::kHarvested ? FruitOutcome::kTimeout : FruitOutcome::kHarvested;
    EXPECT_TRUE(ParseEnum(ToString(o), back));
    EXPECT_EQ(back, o) << ToString(o);
  }
  EXPECT_EQ(EnumNameList<FruitOutcome>().size(), 9u);
  EXPECT_EQ(EnumNameList<PickStatus>(),
            (std::vector<std::string>{"picked", "not_held", "no_ik", "no_path", "lost"}));
  FruitOutcome unchanged = FruitOutcome::kSlip;
  EXPECT_FALSE(ParseEnum("harvest", unchanged));
  EXPECT_EQ(unchanged, FruitOutcome::kSlip);
}

}  // namespace
}  // namespace pomona
