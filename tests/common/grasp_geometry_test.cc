#include "common/grasp_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace pomona
