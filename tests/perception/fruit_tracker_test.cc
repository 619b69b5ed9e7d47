#include "perception/fruit_tracker.h"

#include <gtest/gtest.h>

namespace pomona {
namespace {

GraspEstimate At(double x, double view_distance) {
  GraspEstimate e;
  e.ok = true;
  e.centre_W = Eigen::Vector3d(x, 0, 1);
  e.view_distance_m = view_distance;
  return e;
}

TEST(FruitTrackerTest, FusesViewsOfOneFruitKeepingTheNearest) {
  FruitTracker dut(0.05);
  const int a = dut.Update(At(0.0, 1.0));
  const int b = dut.Update(At(0.5, 1.0));
  EXPECT_NE(a, b);
  EXPECT_EQ(dut.Update(At(0.02, 0.4)), a);  // a close local view of the first fruit
  EXPECT_EQ(dut.Update(At(0.01, 0.9)), a);  // a farther one does not replace it
  ASSERT_EQ(dut.tracks().size(), 2u);
  EXPECT_DOUBLE_EQ(dut.Find(a)->best.centre_W.x(), 0.02);
  EXPECT_EQ(dut.Find(a)->observations, 3);
  EXPECT_EQ(dut.Update(GraspEstimate{}), 0);  // not ok: ignored
  EXPECT_EQ(dut.tracks().size(), 2u);
}

TEST(FruitTrackerTest, AClosedFruitStaysClosed) {
  FruitTracker dut(0.05);
  const int a = dut.Update(At(0.0, 1.0));
  dut.Update(At(0.5, 1.0));
  dut.Close(a);
  ASSERT_EQ(dut.open().size(), 1u);
  EXPECT_EQ(dut.Update(At(0.01, 0.3)), a);  // seen again after the pick: still closed
  EXPECT_EQ(dut.open().size(), 1u);
  EXPECT_DOUBLE_EQ(dut.Find(a)->best.centre_W.x(), 0.0);
}

}  // namespace
}  // namespace pomona
