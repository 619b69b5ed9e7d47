#pragma once

// The physics world of one orchard section in Bullet: static wood (capsules), trellis posts
// (cylinders) and wires (capsules), leaves as thin static boxes that detect contacts but exert no
// force (soft obstacles: a gripper pushes through them, contacts are counted), a ground plane,
// and every fruit as a dynamic sphere held at its spur by a breakable stem.
//
// Stem model: a joint locked in all six degrees of freedom between the spur (the abscission
// point) and the fruit. After each step the wrench the stem carries at the abscission point is
// split into tension N along the stem, twist T about it and bending moment M across it, and
// the stem breaks when
//     (max(N, 0) / N_pull)^2 + (T / T_twist)^2 + (M / M_bend)^2 >= 1,
// with the three thresholds sampled per fruit. A straight pull needs N_pull on its own; lifting
// (bending) and twisting share the budget, so a lift-and-twist pick detaches with less force.
//
// Hanging free (attached, no applied wrench, its stem short of its stops, nothing within a few
// millimetres plus two steps' travel, no robot part, fallen fruit or robot base near its
// bounds), a fruit is stepped by its own pendulum integrator with the stem's springs
// (sim/stem_pendulum.h) instead of the solver, which costs a fraction of a solver island; it is
// handed back to the solver, with its state, before anything can touch it
// (physics.hanging_fruit: solver keeps every fruit in the solver).

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/scenario.h"
#include "sim/orchard.h"

namespace pomona {

// Load on one stem during the last step, at the abscission point.
struct StemLoad {
  double tension_n = 0.0;      // along the stem, positive when pulling the fruit off
  double twist_nm = 0.0;       // |torque about the stem axis|
  double bend_nm = 0.0;        // |bending moment across the stem|
  double failure_index = 0.0;  // >= 1 breaks the stem (formula above)
};

struct Detachment {
  int fruit = 0;        // index into Orchard::fruits
  double time_s = 0.0;  // simulated time of the step that broke the stem
  StemLoad load;        // the load that broke it
  std::string cause;    // the largest term: "pull", "twist" or "bend"
};

// Contact pairs touching in the current step, by kind. (Fruit and leaves are never paired:
// leaves exert no force, and only robot-leaf contacts are counted.)
struct ContactCounts {
  int fruit_wood = 0;    // fruit against branches, spurs, posts or wires
  int fruit_fruit = 0;
  int fruit_ground = 0;
};

// The physics blew up: a body's state is no longer finite, or it gained energy the scene cannot
// give it. The episode cannot go on.
struct SimError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class World {
 public:
  // Builds the world; `orchard` must outlive it. Throws std::invalid_argument for a
  // non-positive physics rate.
  World(const Orchard& orchard, const PhysicsConfig& physics);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Advances `steps` fixed steps of 1 / rate_hz seconds, breaking stems as loads require. Throws
  // SimError naming the body when a fruit's or a robot joint's state is not finite after a step,
  // or moves faster than any body of the scene can (runaway energy: a fruit without an applied
  // wrench above 50 m/s, a robot joint above 200 rad/s).
  void Step(int steps = 1);
  // Called after every step with the time (recording); an empty function removes it.
  void SetStepObserver(std::function<void(double)> observer) { observer_ = std::move(observer); }
  double time() const { return time_; }
  double dt() const { return dt_; }
  int fruit_count() const;

  // State of fruit `i` (index into Orchard::fruits); throws std::out_of_range for a bad index.
  Eigen::Vector3d FruitPosition(int i) const;
  Eigen::Quaterniond FruitOrientation(int i) const;
  Eigen::Vector3d FruitVelocity(int i) const;
  bool IsAttached(int i) const;
  // Whether fruit i hangs free and is stepped as a pendulum now, moving or at rest (see above).
  bool IsPendulum(int i) const;
  const StemLoad& stem_load(int i) const;
  // The largest tension, twist and bending moment stem i has carried (each its own maximum).
  const StemLoad& stem_peak(int i) const;
  const std::vector<Detachment>& detachments() const { return detachments_; }

  // Applies force f (N, world frame, through the fruit centre) and torque tau (N m, world frame)
  // to fruit i on every following step until changed; zero vectors clear it.
  void SetFruitWrench(int i, const Eigen::Vector3d& f, const Eigen::Vector3d& tau);

  ContactCounts CountContacts() const;

  // What a probe sphere (centre in W, radius in m) placed as a robot part would touch: indices
  // into Orchard::branches, ::posts, ::wires, ::leaves and ::fruits, each sorted.
  struct Overlaps {
    std::vector<int> branches, posts, wires, leaves, fruits;
  };
  Overlaps QuerySphere(const Eigen::Vector3d& centre, double radius) const;
  // Positions, orientations and velocities of every fruit, flattened, for determinism checks.
  std::vector<double> Snapshot() const;

  struct Impl;  // defined in sim/world_impl.h, shared with SimRobot
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
  double dt_ = 0.0;
  double time_ = 0.0;
  std::vector<Detachment> detachments_;
  std::function<void(double)> observer_;
};

}  // namespace pomona
