#include "sim/world.h"

#include <gtest/gtest.h>

#include <cstring>

#include "sim/orchard_generator.h"

namespace pomona {
namespace {

using Eigen::Vector3d;

Scenario Load(const std::string& name) {
  return LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
}

class WorldTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = Load("quickstart");
    orchard_ = GenerateOrchard(scenario_.orchard, scenario_.seed);
    ASSERT_GE(orchard_.fruits.size(), 6u);
  }
  double Weight(int i) const { return orchard_.fruits[i].mass * scenario_.physics.gravity_mps2; }
  // Horizontal, from fruit i's branch out along its spur: a push this way meets no wood.
  Vector3d Outward(int i) const {
    for (const Segment& b : orchard_.branches) {
      if ((b.p1 - orchard_.fruits[i].stem_anchor).norm() < 1e-9) return Vector3d(b.p1.x() - b.p0.x(), b.p1.y() - b.p0.y(), 0).normalized();
    }
    ADD_FAILURE() << "no spur ends at fruit " << i << "'s stem";
    return Vector3d::UnitX();
  }
  // Ramps fruit i's external wrench up over 1 s (slowly against the stem's swing and twist),
  // then holds it for 1 s. wrenches[k] goes to fruit first + k.
  static void RampAndHold(World& w, const std::vector<std::pair<Vector3d, Vector3d>>& wrenches, int first = 0) {
    const int ramp = static_cast<int>(1.0 / w.dt());
    for (int k = 1; k <= ramp; ++k) {
      for (size_t i = 0; i < wrenches.size(); ++i) {
        const double s = static_cast<double>(k) / ramp;
        w.SetFruitWrench(first + static_cast<int>(i), s * wrenches[i].first, s * wrenches[i].second);
      }
      w.Step();
    }
    w.Step(static_cast<int>(1.0 / w.dt()));
  }
  Scenario scenario_;
  Orchard orchard_;
};

TEST_F(WorldTest, StemCarriesTheFruitWeightAtRest) {
  World dut(orchard_, scenario_.physics);
  dut.Step(60);
  for (int i = 0; i < dut.fruit_count(); ++i) {
    EXPECT_NEAR(dut.stem_load(i).tension_n, Weight(i), 0.01 * Weight(i)) << "fruit " << i;
    EXPECT_LT(dut.stem_load(i).bend_nm, 1e-3);
    EXPECT_LT(dut.stem_load(i).twist_nm, 1e-3);
  }
}

TEST_F(WorldTest, PullJustBelowThresholdHoldsJustAboveDetaches) {
  const int n = 6;
  for (double k : {0.97, 1.03}) {
    World dut(orchard_, scenario_.physics);
    std::vector<std::pair<Vector3d, Vector3d>> wrenches;
    for (int i = 0; i < n; ++i) {
      // Stem tension = external pull + weight.
      const double pull = k * orchard_.fruits[i].pull_threshold_n - Weight(i);
      wrenches.push_back({Vector3d(0, 0, -pull), Vector3d::Zero()});
    }
    RampAndHold(dut, wrenches);
    for (int i = 0; i < n; ++i) EXPECT_EQ(dut.IsAttached(i), k < 1.0) << "fruit " << i << " k " << k;
    if (k > 1.0) {
      // A detached fruit, still pulled, may knock others off on its way down: check the first n.
      std::vector<Detachment> pulled;
      for (const Detachment& d : dut.detachments()) {
        if (d.fruit < n) pulled.push_back(d);
      }
      ASSERT_EQ(pulled.size(), static_cast<size_t>(n));
      for (const Detachment& d : pulled) {
        EXPECT_EQ(d.cause, "pull");
        EXPECT_NEAR(d.load.tension_n, orchard_.fruits[d.fruit].pull_threshold_n,
                    0.04 * orchard_.fruits[d.fruit].pull_threshold_n);
      }
    }
  }
}

TEST_F(WorldTest, TwistJustBelowThresholdHoldsJustAboveDetaches) {
  // The stem twists against a damped torsion spring: its load runs a little ahead of the applied
  // torque while it turns, hence 5 % rather than the pull's 3 %.
  const int n = 6;
  for (double k : {0.95, 1.05}) {
    World dut(orchard_, scenario_.physics);
    std::vector<std::pair<Vector3d, Vector3d>> wrenches;
    for (int i = 0; i < n; ++i) {
      wrenches.push_back({Vector3d::Zero(),
                          Vector3d(0, 0, k * orchard_.fruits[i].twist_threshold_nm)});
    }
    RampAndHold(dut, wrenches);
    for (int i = 0; i < n; ++i) EXPECT_EQ(dut.IsAttached(i), k < 1.0) << "fruit " << i << " k " << k;
    for (const Detachment& d : dut.detachments()) {
      if (d.fruit < n) EXPECT_EQ(d.cause, "twist");
    }
  }
}

TEST_F(WorldTest, LiftAndTwistDetachesWithLessForceThanAStraightPull) {
  const int n = 6;
  auto run = [&](double pull_frac, double twist_frac) {
    World w(orchard_, scenario_.physics);
    std::vector<std::pair<Vector3d, Vector3d>> wrenches;
    for (int i = 0; i < n; ++i) {
      const Fruit& f = orchard_.fruits[i];
      const double pull = pull_frac * f.pull_threshold_n - Weight(i);
      wrenches.push_back({Vector3d(0, 0, -pull), Vector3d(0, 0, twist_frac * f.twist_threshold_nm)});
    }
    RampAndHold(w, wrenches);
    int attached = 0;
    for (int i = 0; i < n; ++i) attached += w.IsAttached(i);
    return attached;
  };
  EXPECT_EQ(run(0.75, 0.0), n);  // 75 % of the pull alone holds
  EXPECT_EQ(run(0.0, 0.75), n);  // 75 % of the twist alone holds
  EXPECT_EQ(run(0.75, 0.75), 0);  // together they detach

}

TEST_F(WorldTest, PushedFruitSwingsOnItsStemInsteadOfSnappingOff) {
  // The sideways force whose moment at the anchor is 5 % over the bending threshold (what a
  // rigid stem could not hold) swings each fruit out on its stem; it stays on. One fruit at a
  // time, so that no pushed fruit strikes another.
  for (int i = 0; i < 6; ++i) {
    World w(orchard_, scenario_.physics);
    const Fruit& f = orchard_.fruits[i];
    RampAndHold(w, {{1.05 * f.bend_threshold_nm / (f.stem_length + f.radius) * Outward(i), Vector3d::Zero()}}, i);
    const Vector3d hang = (w.FruitPosition(i) - f.stem_anchor).normalized();
    const double swing = std::acos(-hang.z());
    EXPECT_TRUE(w.IsAttached(i)) << "fruit " << i;
    // Static balance on the free hinge, F l cos(a) = W l sin(a) + k a, puts these fruit beyond
    // the stop at bend_limit (up to about 1.35 times that towards a diagonal of the stop).
    EXPECT_GT(swing, 0.95 * f.bend_limit_rad) << "fruit " << i;
    EXPECT_LT(swing, 1.4 * f.bend_limit_rad) << "fruit " << i;
  }
}

TEST_F(WorldTest, LiftPastTheStopDetachesByBendingWithLessForceThanAStraightPull) {
  // A sideways force growing by 2 N/s swings the fruit up to the stem's stop and then bends the
  // stem there until the abscission layer fails. One fruit at a time.
  for (int i = 0; i < 6; ++i) {
    const Fruit& f = orchard_.fruits[i];
    World w(orchard_, scenario_.physics);
    double force = 0.0;
    for (int step = 0; step < static_cast<int>(25.0 / w.dt()) && w.IsAttached(i); ++step) {
      force = 2.0 * step * w.dt();
      w.SetFruitWrench(i, force * Outward(i), Vector3d::Zero());
      w.Step();
    }
    ASSERT_EQ(w.detachments().size(), 1u) << "fruit " << i;
    const Detachment& d = w.detachments()[0];
    EXPECT_EQ(d.fruit, i);
    EXPECT_EQ(d.cause, "bend") << "fruit " << i;
    // Bending carries most of the failure index at the break (the tension the rest).
    EXPECT_GT(d.load.bend_nm, 0.8 * f.bend_threshold_nm) << "fruit " << i;
    EXPECT_LT(force, 0.6 * f.pull_threshold_n) << "fruit " << i;
    // The moment arm at the stop is shorter than the stem plus the radius.
    EXPECT_GT(force, f.bend_threshold_nm / (f.stem_length + f.radius)) << "fruit " << i;
  }
}

TEST_F(WorldTest, DetachedFruitFallsToTheGround) {
  World dut(orchard_, scenario_.physics);
  const double z0 = orchard_.fruits[0].centre.z();
  dut.SetFruitWrench(0, Vector3d(0, 0, -1.2 * orchard_.fruits[0].pull_threshold_n),
                     Vector3d::Zero());
  for (int k = 0; k < 24 && dut.IsAttached(0); ++k) dut.Step();  // the stem's load lags by 10 ms
  ASSERT_FALSE(dut.IsAttached(0));
  dut.SetFruitWrench(0, Vector3d::Zero(), Vector3d::Zero());
  dut.Step(static_cast<int>(3.0 / dut.dt()));
  EXPECT_LT(dut.FruitPosition(0).z(), z0 - 0.2);
  EXPECT_LT(dut.FruitPosition(0).z(), 0.5);
  for (int i = 1; i < dut.fruit_count(); ++i) EXPECT_TRUE(dut.IsAttached(i));
}

// A kick no part of the scene can give (10^5 N on a 0.2 kg apple for one step, 50 000 g) sends
// the fruit off faster than anything falls or swings: once the push is gone, the world stops with
// SimError naming that fruit instead of stepping on with nonsense.
TEST_F(WorldTest, RunawayEnergyEndsTheStepNamingTheBody) {
  World dut(orchard_, scenario_.physics);
  dut.SetFruitWrench(3, Vector3d(0, 0, -1.2 * orchard_.fruits[3].pull_threshold_n), Vector3d::Zero());
  for (int k = 0; k < 24 && dut.IsAttached(3); ++k) dut.Step();
  ASSERT_FALSE(dut.IsAttached(3));
  const double t0 = dut.time();
  dut.SetFruitWrench(3, Vector3d(1e5, 0, 0), Vector3d::Zero());
  dut.Step();  // pushed: not judged
  dut.SetFruitWrench(3, Vector3d::Zero(), Vector3d::Zero());
  try {
    dut.Step(240);
    FAIL() << "no SimError";
  } catch (const SimError& e) {
    EXPECT_NE(std::string(e.what()).find("fruit 3 moves at"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("runaway energy"), std::string::npos) << e.what();
  }
  EXPECT_LT(dut.time() - t0, 0.05);  // within a few steps of the kick
}

class HangStillTest : public ::testing::TestWithParam<std::tuple<const char*, bool>> {};

TEST_P(HangStillTest, FruitMoveLessThanOneMillimetreInTenSeconds) {
  Scenario s = Load(std::get<0>(GetParam()));
  s.physics.sleeping = std::get<1>(GetParam());
  const Orchard orchard = GenerateOrchard(s.orchard, s.seed);
  World dut(orchard, s.physics);
  dut.Step(static_cast<int>(10.0 * s.physics.rate_hz));
  EXPECT_NEAR(dut.time(), 10.0, 1e-9);
  for (int i = 0; i < dut.fruit_count(); ++i) {
    EXPECT_LT((dut.FruitPosition(i) - orchard.fruits[i].centre).norm(), 1e-3) << "fruit " << i;
    EXPECT_TRUE(dut.IsAttached(i));
  }
  const ContactCounts c = dut.CountContacts();
  EXPECT_EQ(c.fruit_wood, 0);
  EXPECT_EQ(c.fruit_fruit, 0);
  EXPECT_EQ(c.fruit_ground, 0);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, HangStillTest,
                         ::testing::Combine(::testing::Values("paper_fankhauser", "trellis"),
                                            ::testing::Bool()));

TEST_F(WorldTest, SameSeedSameStateBitForBit) {
  auto run = [&](std::uint64_t seed) {
    const Orchard o = GenerateOrchard(scenario_.orchard, seed);
    World w(o, scenario_.physics);
    w.Step(100);
    // Knock two fruit off so that falling, bouncing and rolling are part of the comparison.
    w.SetFruitWrench(0, Vector3d(3, 0, -60), Vector3d(0, 0, 0.1));
    w.SetFruitWrench(1, Vector3d(0, 20, 0), Vector3d::Zero());
    w.Step(10);
    w.SetFruitWrench(0, Vector3d::Zero(), Vector3d::Zero());
    w.SetFruitWrench(1, Vector3d::Zero(), Vector3d::Zero());
    w.Step(900);
    return w.Snapshot();
  };
  const std::vector<double> a = run(scenario_.seed), b = run(scenario_.seed);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_NE(a, run(scenario_.seed + 1));
}

TEST_F(WorldTest, LeavesAreCollidersForRobotParts) {
  // Leaves push nothing, but a robot part passing through them registers each contact.
  World dut(orchard_, scenario_.physics);
  ASSERT_GT(orchard_.leaves.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    const World::Overlaps hits = dut.QuerySphere(orchard_.leaves[i].X_WL.translation(), 0.002);
    EXPECT_TRUE(std::binary_search(hits.leaves.begin(), hits.leaves.end(), i)) << "leaf " << i;
  }
  // A probe inside a fruit finds that fruit; one far above the canopy finds nothing.
  const World::Overlaps in_fruit = dut.QuerySphere(orchard_.fruits[2].centre, 0.01);
  EXPECT_EQ(in_fruit.fruits, std::vector<int>{2});
  EXPECT_TRUE(in_fruit.branches.empty());
  const World::Overlaps sky = dut.QuerySphere(Vector3d(0, 0, 10), 0.1);
  EXPECT_TRUE(sky.branches.empty() && sky.leaves.empty() && sky.fruits.empty());
  // A probe on the leader touches wood.
  EXPECT_FALSE(dut.QuerySphere(orchard_.trees[0].base + Vector3d(0, 0, 0.3), 0.01).branches.empty());
}

// Fruit i pushed sideways (along `dir`) by `force` N for 0.2 s, then let go: the offset of its
// centre from where it hung, along dir, every step of the next `seconds`; `pendulum_steps`
// counts the steps it spent as a pendulum.
std::vector<double> SwingAfterPush(const Orchard& orchard, const PhysicsConfig& physics, int i, const Vector3d& dir,
                                   double force, double seconds, int* pendulum_steps) {
  World w(orchard, physics);
  w.Step(24);
  const Vector3d rest = w.FruitPosition(i);
  w.SetFruitWrench(i, force * dir, Vector3d::Zero());
  w.Step(48);
  w.SetFruitWrench(i, Vector3d::Zero(), Vector3d::Zero());
  std::vector<double> out;
  for (int k = 0; k < static_cast<int>(seconds / w.dt()); ++k) {
    w.Step();
    out.push_back((w.FruitPosition(i) - rest).dot(dir));
    if (pendulum_steps && w.IsPendulum(i)) ++*pendulum_steps;
  }
  return out;
}

// Let go after a push, a free fruit swings as a damped pendulum on its stem with the period and
// the decay of the small-angle theory: restoring k + m g l and inertia I0 + m l^2 about the
// anchor, damped at half of critical (half period pi / (wn sqrt(0.75)), each swing 0.163 of the
// one before). (The solver's joint swings 25 - 55 % slower: docs/physics.md.)
TEST_F(WorldTest, AFreeFruitSwingsAsItsStemsSpringsSay) {
  for (int i = 0; i < 6; ++i) {
    const Fruit& f = orchard_.fruits[i];
    const double l = (f.stem_anchor - f.centre).norm();
    int pendulum_steps = 0;
    const std::vector<double> x = SwingAfterPush(orchard_, scenario_.physics, i, Outward(i),
                                                 0.08 * f.bend_threshold_nm / (f.stem_length + f.radius), 1.0,
                                                 &pendulum_steps);
    EXPECT_GT(pendulum_steps, 0.9 * static_cast<double>(x.size())) << "fruit " << i;
    std::vector<double> crossings, extremes;
    for (size_t k = 1; k + 1 < x.size(); ++k) {
      if ((x[k - 1] > 0) != (x[k] > 0)) crossings.push_back((k - 1 + x[k - 1] / (x[k - 1] - x[k])) / scenario_.physics.rate_hz);
      if (std::abs(x[k]) > std::abs(x[k - 1]) && std::abs(x[k]) >= std::abs(x[k + 1])) extremes.push_back(x[k]);
    }
    ASSERT_GE(crossings.size(), 2u) << "fruit " << i;
    ASSERT_GE(extremes.size(), 2u) << "fruit " << i;
    const double inertia = 0.4 * f.mass * f.radius * f.radius + f.mass * l * l;
    const double wn = std::sqrt((f.bend_stiffness_nm_per_rad + f.mass * scenario_.physics.gravity_mps2 * l) / inertia);
    EXPECT_NEAR(crossings[1] - crossings[0], M_PI / (wn * std::sqrt(0.75)), 0.02 * M_PI / wn) << "fruit " << i;
    EXPECT_NEAR(-extremes[1] / extremes[0], std::exp(-M_PI * 0.5 / std::sqrt(0.75)), 0.02) << "fruit " << i;
  }
}

// A fruit on a limp stem (no bending spring) let go 30 degrees out swings down as a pendulum
// towards a branch that lies 3 mm beside the bottom of its arc: it is handed to the solver
// before it reaches the wood (no step as a pendulum overlaps anything), the solver takes the
// knock and keeps the fruit, which comes to rest 3 mm from the wood (within twice the gap).
TEST_F(WorldTest, APendulumGoesBackToTheSolverBeforeItTouchesAnything) {
  Orchard o;
  Fruit f = orchard_.fruits[0];
  const double l = (f.stem_anchor - f.centre).norm();
  f.bend_stiffness_nm_per_rad = 0.0;
  f.stem_anchor = Vector3d(0, 0, 2.0);
  f.centre = f.stem_anchor + l * Vector3d(std::sin(M_PI / 6), 0, -std::cos(M_PI / 6));
  o.fruits = {f};
  Segment wood;
  wood.r0 = wood.r1 = 0.01;
  wood.p0 = f.stem_anchor + Vector3d(-f.radius - 0.003 - wood.r0, -0.3, -l);
  wood.p1 = wood.p0 + Vector3d(0, 0.6, 0);
  o.branches = {wood};
  World w(o, scenario_.physics);
  int to_solver = 0, to_pendulum = 0, knocks = 0;
  bool was = w.IsPendulum(0);
  EXPECT_FALSE(was);
  for (int k = 0; k < 480; ++k) {
    w.Step();
    const bool now = w.IsPendulum(0);
    to_solver += was && !now;
    to_pendulum += !was && now;
    was = now;
    knocks += w.CountContacts().fruit_wood;
    if (!now) continue;
    const World::Overlaps hit = w.QuerySphere(w.FruitPosition(0), f.radius);
    EXPECT_TRUE(hit.branches.empty()) << "step " << k;
  }
  EXPECT_TRUE(w.IsAttached(0));
  EXPECT_GE(to_solver, 1);
  EXPECT_EQ(to_pendulum, 1);  // after the first step
  EXPECT_GT(knocks, 0);       // the wood was in its way
  EXPECT_FALSE(w.IsPendulum(0));
}

TEST_F(WorldTest, RejectsBadInput) {
  PhysicsConfig bad = scenario_.physics;
  bad.rate_hz = 0.0;
  EXPECT_THROW(World(orchard_, bad), std::invalid_argument);
  World dut(orchard_, scenario_.physics);
  EXPECT_THROW(dut.FruitPosition(-1), std::out_of_range);
  EXPECT_THROW(dut.IsAttached(dut.fruit_count()), std::out_of_range);
}

}  // namespace
}  // namespace pomona
