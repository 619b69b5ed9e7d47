#include "episode/report.h"

#include <gtest/gtest.h>

namespace pomona {
namespace {

FruitRecord Fruit(const std::string& outcome, bool reachable, bool detected, double err_cm, double err_deg,
                  double cycle) {
  FruitRecord f;
  EXPECT_TRUE(ParseEnum(outcome, f.outcome)) << outcome;
  f.reachable = f.pre_grasp_reachable = reachable;
  f.detected = detected;
  f.centre_error_cm = detected ? err_cm : -1.0;
  f.orientation_error_deg = detected ? err_deg : -1.0;
  f.cycle_time_s = cycle;
  return f;
}

TEST(HarvestReportTest, SumsEpisodesIntoRatesAndErrors) {
  EpisodeResult a, b;
  a.fruits = {Fruit("harvested", true, true, 3.0, 4.0, 6.0), Fruit("no_path", true, true, 0.0, 0.0, 0.0),
              Fruit("not_detected", false, false, 0, 0, 0)};
  b.fruits = {Fruit("harvested", true, true, 4.0, 3.0, 8.0), Fruit("harvested", false, true, 0.0, 0.0, 10.0)};
  b.fruits[1].pre_grasp_reachable = true;  // its pre-grasp pose is free, its grasp is not
  a.sim_time_s = 10.0;
  b.sim_time_s = 5.0;
  a.branch_collisions = 1;
  a.wall_time_s = 3.0, b.wall_time_s = 1.0;
  a.wall_stage_s[static_cast<size_t>(Stage::kPhysics)] = 2.0;
  b.wall_stage_s[static_cast<size_t>(Stage::kRendering)] = 0.5;
  const nlohmann::json r = HarvestReport(Scenario{}, {a, b}, 2.5);
  // The profile is per episode: a mean of 2 s wall, 1 s physics, 0.25 s rendering, 0.75 s other.
  EXPECT_DOUBLE_EQ(r["wall_stage_s"]["physics"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(r["wall_stage_s"]["rendering"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(r["wall_stage_s"]["other"].get<double>(), 0.75);
  EXPECT_NE(SummaryTable(r).find("physics 1.00 s, rendering 0.25 s"), std::string::npos) << SummaryTable(r);
  EXPECT_EQ(r["episodes"], 2);
  EXPECT_EQ(r["fruits_total"], 5);
  EXPECT_EQ(r["fruits_reachable"], 3);
  EXPECT_EQ(r["fruits_detected"], 4);
  EXPECT_EQ(r["fruits_harvested"], 3);
  EXPECT_DOUBLE_EQ(r["success_rate"].get<double>(), 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(r["success_rate_reachable"].get<double>(), 2.0 / 3.0);
  EXPECT_EQ(r["fruits_pre_grasp_reachable"], 4);
  EXPECT_DOUBLE_EQ(r["success_rate_pre_grasp_reachable"].get<double>(), 3.0 / 4.0);
  EXPECT_DOUBLE_EQ(r["success_rate_detected"].get<double>(), 3.0 / 4.0);
  EXPECT_EQ(r["outcomes"]["harvested"], 3);
  EXPECT_EQ(r["outcomes"]["no_path"], 1);
  EXPECT_EQ(r["outcomes"]["slip"], 0);
  EXPECT_DOUBLE_EQ(r["rmse_centre_cm"].get<double>(), std::sqrt((9.0 + 16.0) / 4.0));
  EXPECT_DOUBLE_EQ(r["rmse_orientation_deg"].get<double>(), std::sqrt((16.0 + 9.0) / 4.0));
  EXPECT_DOUBLE_EQ(r["cycle_time_s"]["mean"].get<double>(), 8.0);
  EXPECT_DOUBLE_EQ(r["cycle_time_s"]["median"].get<double>(), 8.0);
  EXPECT_DOUBLE_EQ(r["sim_time_s"].get<double>(), 15.0);
  EXPECT_EQ(r["branch_collisions"], 1);
  EXPECT_EQ(r["fruits"].size(), 5u);
  EXPECT_NE(SummaryTable(r).find("60.0 % of all"), std::string::npos);
  // Two episodes, 1 of 3 and 2 of 2 harvested: a resample is both of one (1/3 or 1, a quarter of
  // the time each) or one of each (3/5), so the 95 % interval runs from 1/3 to 1.
  EXPECT_DOUBLE_EQ(r["success_rate_ci95"][0].get<double>(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(r["success_rate_ci95"][1].get<double>(), 1.0);
  EXPECT_NE(SummaryTable(r).find("33.3 - 100.0 % of all"), std::string::npos);
  // Episodes alike leave no spread; the interval is the same each time it is made.
  const nlohmann::json same = HarvestReport(Scenario{}, {a, a, a, a}, 1.0);
  EXPECT_DOUBLE_EQ(same["success_rate_ci95"][0].get<double>(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(same["success_rate_ci95"][1].get<double>(), 1.0 / 3.0);
  EXPECT_EQ(HarvestReport(Scenario{}, {a, b, b, a, b}, 1.0)["success_rate_ci95"],
            HarvestReport(Scenario{}, {a, b, b, a, b}, 1.0)["success_rate_ci95"]);
  EXPECT_EQ(HarvestReport(Scenario{}, {}, 0.0)["success_rate_ci95"], nlohmann::json::array({0.0, 0.0}));
}

TEST(HarvestReportTest, ExpectationsNameWhatIsWrong) {
  const Expectation e = ParseExpectation("cycle_time_s.median<=8");
  EXPECT_EQ(e.key, "cycle_time_s.median");
  EXPECT_FALSE(e.at_least);
  EXPECT_DOUBLE_EQ(e.value, 8.0);
  EXPECT_TRUE(ParseExpectation("success_rate>=0.8").at_least);
  EXPECT_THROW(ParseExpectation("success_rate=0.8"), std::invalid_argument);
  EXPECT_THROW(ParseExpectation(">=0.8"), std::invalid_argument);
  EXPECT_THROW(ParseExpectation("success_rate>=high"), std::invalid_argument);
  const nlohmann::json r = HarvestReport(Scenario{}, {}, 0.0);
  EXPECT_DOUBLE_EQ(ReportValue(r, "outcomes.slip"), 0.0);
  try {
    ReportValue(r, "strategy");
    FAIL();
  } catch (const std::invalid_argument& x) {
    EXPECT_NE(std::string(x.what()).find("'strategy' is not a number"), std::string::npos);
  }
  EXPECT_THROW(ReportValue(r, "cycle_time_s.mode"), std::invalid_argument);
}

}  // namespace
}  // namespace pomona
