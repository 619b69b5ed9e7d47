#include "common/grasp_geometry.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pomona {
namespace {

TEST(GraspGeometryTest, ApproachCandidatesFillTheConeInOrderAndTurnWithThePhase) {
  const Eigen::Vector3d sight = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  for (int samples : {kApproachSamples, 960}) {
    const auto dirs = ApproachCandidates(sight, samples);
    ASSERT_EQ(dirs.size(), static_cast<size_t>(samples + 1));
    EXPECT_NEAR((dirs[0] - sight).norm(), 0.0, 1e-12);
    for (size_t i = 1; i < dirs.size(); ++i) {
      EXPECT_NEAR(dirs[i].norm(), 1.0, 1e-12);
      EXPECT_LE(std::acos(dirs[i].dot(sight)), kApproachCone + 1e-12);
      EXPECT_LE(dirs[i].dot(sight), dirs[i - 1].dot(sight) + 1e-12);  // ordered by angle
    }
    // The last ring reaches the cone's edge to within half a ring's spacing.
    EXPECT_GT(std::acos(dirs.back().dot(sight)), kApproachCone - 0.02);
  }
  // A full turn is the same set; a half turn keeps each direction's angle to the line of sight
  // and mirrors it through the line of sight.
  const auto a = ApproachCandidates(sight), full = ApproachCandidates(sight, kApproachSamples, 2 * M_PI),
             half = ApproachCandidates(sight, kApproachSamples, M_PI);
  for (size_t i = 1; i < a.size(); ++i) {
    EXPECT_NEAR((a[i] - full[i]).norm(), 0.0, 1e-9);
    EXPECT_NEAR(a[i].dot(sight), half[i].dot(sight), 1e-12);
    EXPECT_NEAR((a[i] + half[i] - 2 * a[i].dot(sight) * sight).norm(), 0.0, 1e-9);
  }
}

// Wood blocking the directions within `blocked` (rad) of the unit `axis`: the clearance grows
// 3 mm per degree beyond that rim, up to 0.1 m.
double DiscClearance(const Eigen::Vector3d& axis, double blocked, const Eigen::Vector3d& d) {
  const double angle = std::acos(std::clamp(d.dot(axis), -1.0, 1.0));
  return std::min(0.1, (angle - blocked) * 180.0 / M_PI * 3e-3);
}

TEST(GraspGeometryTest, RefinedApproachFindsTheNearestFreeDirectionBetweenTheCandidates) {
  const Eigen::Vector3d sight = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const Eigen::Vector3d across = sight.cross(Eigen::Vector3d::UnitY()).normalized();
  // Free straight ahead: the line of sight itself.
  double c = 0.0;
  const Eigen::Vector3d straight = RefinedApproach(sight, [](const Eigen::Vector3d&, double, double) { return 0.05; }, &c);
  EXPECT_NEAR((straight - sight).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(c, 0.05);
  // Wood blocking a disc of radius b about a direction 8 deg off the line of sight: the safe
  // 30 mm less 1 mm is wanted, reached (b + 29 / 3) deg from the disc's centre, so the nearest
  // such direction is (b + 29 / 3 - 8) deg from the line of sight, straight away from the disc.
  const Eigen::Vector3d centre = Eigen::AngleAxisd(8.0 * M_PI / 180.0, across) * sight;
  double worst_refined = 0.0, sum_refined = 0.0, sum_picked = 0.0, last = 0.0;
  int n = 0;
  for (double b_deg = 10.0; b_deg <= 20.0; b_deg += 0.25, ++n) {
    const double b = b_deg * M_PI / 180.0;
    auto clearance = [&](const Eigen::Vector3d& d, double = 0.0, double = 0.0) { return DiscClearance(centre, b, d); };
    const double away = (b_deg + 29.0 / 3.0 - 8.0) * M_PI / 180.0;
    const Eigen::Vector3d expected = Eigen::AngleAxisd(-away, across) * sight;
    const Eigen::Vector3d r = RefinedApproach(sight, clearance, &c);
    EXPECT_NEAR(r.norm(), 1.0, 1e-12);
    EXPECT_GE(c, kSafeClearance - 1e-3 - 1e-9);
    EXPECT_NEAR(c, clearance(r), 1e-12);
    worst_refined = std::max(worst_refined, ApproachAngleDeg(r, expected));
    sum_refined += ApproachAngleDeg(r, expected);
    const std::vector<Eigen::Vector3d> dirs = ApproachCandidates(sight);
    std::vector<double> cs;
    for (const auto& d : dirs) cs.push_back(clearance(d));
    sum_picked += ApproachAngleDeg(dirs[ChooseApproach(cs)], expected);
    // The disc grew by 0.25 deg: the answer moves out by as much, not by a candidate's step.
    if (n > 0) {
      EXPECT_NEAR(ApproachAngleDeg(r, sight) - last, 0.25, 0.05) << b_deg;
    }
    last = ApproachAngleDeg(r, sight);
  }
  std::printf("refined: mean %.2f, worst %.2f deg; picked candidate: mean %.2f deg\n", sum_refined / n, worst_refined,
              sum_picked / n);
  EXPECT_LT(worst_refined, 0.5);
  EXPECT_LT(sum_refined, 0.2 * sum_picked);
}

TEST(GraspGeometryTest, TurnApproachTurnsUpAndSidewaysByTheOffsetCappedAtTheCone) {
  const Eigen::Vector3d a = Eigen::Vector3d::UnitY();  // into the row
  EXPECT_EQ(TurnApproach(a, Eigen::Vector2d::Zero()), a);
  const double d = 20.0 * M_PI / 180.0;
  const Eigen::Vector3d up = TurnApproach(a, Eigen::Vector2d(d, 0.0));
  EXPECT_NEAR(ApproachAngleDeg(up, a), 20.0, 1e-9);
  EXPECT_NEAR(up.z(), std::sin(d), 1e-12);  // upwards
  EXPECT_NEAR(up.x(), 0.0, 1e-12);
  const Eigen::Vector3d side = TurnApproach(a, Eigen::Vector2d(0.0, d));
  EXPECT_NEAR(side.x(), std::sin(d), 1e-12);  // towards a x z = +x
  EXPECT_NEAR(side.z(), 0.0, 1e-12);
  // 60 deg asked, the cone's 45 given, in the asked direction.
  const Eigen::Vector3d far = TurnApproach(a, Eigen::Vector2d(-M_PI / 3.0, 0.0));
  EXPECT_NEAR(ApproachAngleDeg(far, a), 45.0, 1e-9);
  EXPECT_LT(far.z(), 0.0);
  // A vertical approach turns about x.
  const Eigen::Vector3d v = TurnApproach(-Eigen::Vector3d::UnitZ(), Eigen::Vector2d(d, 0.0));
  EXPECT_NEAR(v.x(), 0.0, 1e-12);
  EXPECT_NEAR(ApproachAngleDeg(v, -Eigen::Vector3d::UnitZ()), 20.0, 1e-9);
}

}  // namespace
}  // namespace pomona
