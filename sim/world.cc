#include "sim/world.h"

#include "sim/world_impl.h"

#include "common/profile.h"

#include "sim/grid.h"
#include "sim/sim_robot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>

namespace pomona {
namespace {
// Damping of the stem's swing and twist, as fractions of critical: a push sets a fruit swinging
// for a period or two, not for ever; a twist settles without overshooting.
constexpr double kSwingDampingRatio = 0.5;
constexpr double kTwistDampingRatio = 1.0;
// s, the time constant of the stem load's low-pass filter.
constexpr double kStemLoadTimeConstant = 0.01;
// Speeds no body of the scene reaches but by the solver feeding energy into it: a fruit falling
// from the tallest tree lands at about 10 m/s (one pushed by an applied wrench is not judged:
// that energy comes from outside), and the UR5's joints are driven at most 3.2 rad/s, though a
// light wrist struck in a contact spins briefly several times faster.
constexpr double kRunawayFruitSpeed = 50.0;   // m/s
constexpr double kRunawayJointSpeed = 200.0;  // rad/s
// m: the side of the grid cells whose leaves share one static compound (below): about a
// gripper's reach, so that a robot link's bounds meet a few cells, each of some tens of leaves.
constexpr double kLeafCell = 0.3;
// rad: the torsion spring's stop, far beyond any twist threshold / stiffness in use.
constexpr double kTwistLimit = 2.5;
// Fraction of a fruit's angular velocity lost per second (the engine's damping).
constexpr double kFruitAngularDamping = 0.1;
// A hanging fruit is a pendulum only while no collider comes within this gap of it (plus twice
// the distance it moves in a step) and its stem stays within this fraction of its stops; it
// becomes one again only with twice the gap and a smaller fraction, so that it does not change
// hands every step at the edge.
constexpr double kPendulumGap = 0.002;      // m
constexpr double kPendulumStopShare = 0.8;
constexpr double kPendulumReturnShare = 0.7;
// m: the gap beyond a fruit's reach within which wood and other fruit are watched; the gaps
// above stay under half of it.
constexpr double kNeighbourMargin = 0.05;

// For each fruit, what its reach (the ball about its anchor that the fruit sweeps) meets, with
// `margin` to spare: the wood within it and the fruit whose reach meets its own.
void FindNeighbours(std::vector<World::Impl::FruitBody>& fruits, const std::vector<Segment>& wood, double margin) {
  auto reach = [](const World::Impl::FruitBody& f) { return f.pendulum.offset.norm() + f.radius; };
  double most = 0.0;
  Grid anchors;
  for (size_t i = 0; i < fruits.size(); ++i) {
    most = std::max(most, reach(fruits[i]));
    anchors.Insert(static_cast<int>(i), fruits[i].pendulum.anchor, fruits[i].pendulum.anchor);
  }
  for (size_t w = 0; w < wood.size(); ++w) {
    const Segment& s = wood[w];
    const Eigen::Vector3d pad = Eigen::Vector3d::Constant(s.max_radius() + most + margin);
    anchors.Any(s.p0.cwiseMin(s.p1) - pad, s.p0.cwiseMax(s.p1) + pad, [&](int i) {
      auto& f = fruits[static_cast<size_t>(i)];
      if (SphereCapsuleGap(f.pendulum.anchor, reach(f) + margin, s) < 0.0) f.near_wood.push_back(static_cast<int>(w));
      return false;
    });
  }
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(2.0 * most + margin);
  for (size_t i = 0; i < fruits.size(); ++i) {
    auto& f = fruits[i];
    anchors.Any(f.pendulum.anchor - pad, f.pendulum.anchor + pad, [&](int j) {
      const auto& g = fruits[static_cast<size_t>(j)];
      if (static_cast<size_t>(j) != i && (f.pendulum.anchor - g.pendulum.anchor).norm() < reach(f) + reach(g) + margin) {
        f.near_fruit.push_back(j);
      }
      return false;
    });
    std::sort(f.near_fruit.begin(), f.near_fruit.end());
  }
}
}  // namespace

World::World(const Orchard& orchard, const PhysicsConfig& physics) : impl_(new Impl) {
  if (!(physics.rate_hz > 0.0)) {
    throw std::invalid_argument("World: physics.rate_hz must be positive, got " +
                                std::to_string(physics.rate_hz));
  }
  dt_ = 1.0 / physics.rate_hz;
  Impl& m = *impl_;
  m.world.setGravity(btVector3(0, 0, -physics.gravity_mps2));
  m.world.getSolverInfo().m_numIterations = physics.solver_iterations;
  // Static wood and leaves never move: recomputing their bounding boxes every step (Bullet's
  // default) would cost more than the whole simulation of the fruit.
  m.world.setForceUpdateAllAabbs(false);

  m.sleeping = physics.sleeping;
  m.pendulums = physics.hanging_fruit == HangingFruit::kPendulum;
  m.AddStatic(new btStaticPlaneShape(btVector3(0, 0, 1), 0), btTransform::getIdentity(), kGround,
              0);
  auto capsule = [&m](const Segment& s, double r) {
    Segment c = s;
    c.r0 = c.r1 = r;
    m.wood.push_back(c);
  };
  for (size_t i = 0; i < orchard.branches.size(); ++i) {
    const Segment& s = orchard.branches[i];
    m.AddStatic(new btCapsuleShapeZ(s.max_radius(), s.length()), AlongSegment(s), kWood,
                static_cast<int>(i));
    capsule(s, s.max_radius());
  }
  for (size_t i = 0; i < orchard.posts.size(); ++i) {
    const Segment& s = orchard.posts[i];
    m.AddStatic(new btCylinderShapeZ(btVector3(s.r0, s.r0, 0.5 * s.length())), AlongSegment(s),
                kPost, static_cast<int>(i));
    capsule(s, s.r0);
  }
  for (size_t i = 0; i < orchard.wires.size(); ++i) {
    const Segment& s = orchard.wires[i];
    m.AddStatic(new btCapsuleShapeZ(s.r0, s.length()), AlongSegment(s), kWire,
                static_cast<int>(i));
    capsule(s, s.r0);
  }
  // Leaves as the boxes of a few hundred static compounds, one for each cell of a grid, not as
  // thousands of bodies: Bullet walks every collision object several times a step (activation,
  // islands, bounds, kinematic state), and there the leaves were nine in ten of them. A contact
  // with a leaf names its compound (user index 2: the cell) and its box (the child index).
  std::map<std::array<int, 3>, int> cell_of;
  std::vector<btCompoundShape*> cells;
  for (size_t i = 0; i < orchard.leaves.size(); ++i) {
    const Leaf& l = orchard.leaves[i];
    const Eigen::Vector3d at = l.X_WL.translation();
    const std::array<int, 3> key{static_cast<int>(std::floor(at.x() / kLeafCell)),
                                 static_cast<int>(std::floor(at.y() / kLeafCell)),
                                 static_cast<int>(std::floor(at.z() / kLeafCell))};
    const auto [it, fresh] = cell_of.try_emplace(key, static_cast<int>(cells.size()));
    if (fresh) {
      cells.push_back(static_cast<btCompoundShape*>(m.Keep(new btCompoundShape(true))));
      m.leaf_cells.emplace_back();
    }
    auto* box = m.Keep(new btBoxShape(btVector3(0.5 * l.length, 0.5 * l.width, 0.5 * l.thickness)));
    box->setMargin(std::min(0.0004, 0.25 * l.thickness));  // the default 4 cm swamps a leaf
    const Eigen::Quaterniond q(l.X_WL.linear());
    cells[static_cast<size_t>(it->second)]->addChildShape(btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), ToBt(at)), box);
    m.leaf_cells[static_cast<size_t>(it->second)].push_back(static_cast<int>(i));
  }
  for (size_t c = 0; c < cells.size(); ++c) {
    m.AddStatic(cells[c], btTransform::getIdentity(), kLeaf, static_cast<int>(c), /*keep=*/false);
  }

  m.fruits.resize(orchard.fruits.size());
  for (size_t i = 0; i < orchard.fruits.size(); ++i) {
    const Fruit& f = orchard.fruits[i];
    btCollisionShape* sphere = m.Keep(new btSphereShape(f.radius));
    btVector3 inertia;
    sphere->calculateLocalInertia(f.mass, inertia);
    btRigidBody::btRigidBodyConstructionInfo info(f.mass, nullptr, sphere, inertia);
    info.m_startWorldTransform = btTransform(btQuaternion::getIdentity(), ToBt(f.centre));
    info.m_friction = 1.0;  // Bullet multiplies friction coefficients: the finger pads set the grip
    info.m_rollingFriction = 0.001;
    info.m_restitution = 0.1;
    info.m_linearDamping = 0.05;
    info.m_angularDamping = kFruitAngularDamping;
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(kFruit);
    body->setUserIndex2(static_cast<int>(i));
    body->setSleepingThresholds(0.005, 0.02);
    if (!physics.sleeping) body->setActivationState(DISABLE_DEACTIVATION);
    m.world.addRigidBody(body.get(), kGroupFruit, kMaskFruit);

    Impl::FruitBody& fb = m.fruits[i];
    fb.body = body.get();
    fb.anchor = f.stem_anchor;
    fb.axis = (f.stem_anchor - f.centre).normalized();
    fb.pull_threshold = f.pull_threshold_n;
    fb.twist_threshold = f.twist_threshold_nm;
    fb.bend_threshold = f.bend_threshold_nm;
    // The stem frame sits at the anchor (in the fruit's frame: anchor - centre) with its x axis
    // along the stem: twist about x turns against a torsion spring (or is locked), bending
    // about y and z swings freely up to the stop against a weak, damped spring.
    const Eigen::Quaterniond along = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), fb.axis);
    const btTransform frame_in_fruit(btQuaternion(along.x(), along.y(), along.z(), along.w()),
                                     ToBt(f.stem_anchor - f.centre));
    // Rotation order z-y-x: x, the last, is the fruit's own stem axis whichever way it swings.
    auto stem = std::make_unique<btGeneric6DofSpring2Constraint>(*body, frame_in_fruit, RO_ZYX);
    stem->setLinearLowerLimit(btVector3(0, 0, 0));
    stem->setLinearUpperLimit(btVector3(0, 0, 0));
    const double swing = f.bend_limit_rad;
    const double turn = f.twist_stiffness_nm_per_rad > 0.0 ? kTwistLimit : 0.0;
    stem->setAngularLowerLimit(btVector3(-turn, -swing, -swing));
    stem->setAngularUpperLimit(btVector3(turn, swing, swing));
    StemPendulum& p = fb.pendulum;
    p.mass = f.mass;
    p.spin_inertia = 0.4 * f.mass * f.radius * f.radius;  // a solid sphere about its centre
    p.anchor = f.stem_anchor;
    p.offset = f.stem_anchor - f.centre;
    p.R_FS = along.toRotationMatrix();
    p.R_WA = p.R_FS;  // the fruit frame is W at rest
    p.angular_damping = kFruitAngularDamping;
    // A spring of `stiffness` damped at `ratio` of critical for a rotation with moment of
    // inertia `inertia` (kg m^2) and total stiffness `restoring` (N m / rad), on angle `axis`
    // (0 twist, 1 and 2 swing): the joint's and the pendulum's.
    auto spring = [&](int axis, double stiffness, double ratio, double inertia, double restoring) {
      p.stiffness[axis] = stiffness;
      p.damping[axis] = 2.0 * ratio * std::sqrt(restoring * inertia);
      stem->enableSpring(3 + axis, true);
      stem->setStiffness(3 + axis, p.stiffness[axis]);
      stem->setDamping(3 + axis, p.damping[axis]);
      stem->setEquilibriumPoint(3 + axis, 0.0);
    };
    if (turn > 0.0) spring(0, f.twist_stiffness_nm_per_rad, kTwistDampingRatio, p.spin_inertia, f.twist_stiffness_nm_per_rad);
    if (swing > 0.0) {
      // Swinging about the anchor, gravity adds m g l to the spring.
      const double l = p.offset.norm();
      const double restoring = f.bend_stiffness_nm_per_rad + f.mass * physics.gravity_mps2 * l;
      for (int axis : {1, 2}) {
        spring(axis, f.bend_stiffness_nm_per_rad, kSwingDampingRatio, p.spin_inertia + f.mass * l * l, restoring);
      }
    }
    fb.swings = turn > 0.0 && swing > 0.0;
    fb.radius = f.radius;
    fb.bend_limit = swing;
    stem->setJointFeedback(&fb.feedback);
    stem->enableFeedback(true);
    m.world.addConstraint(stem.get(), true);
    fb.stem = stem.get();
    fb.load.tension_n = f.mass * physics.gravity_mps2;
    fb.force_lp = fb.load.tension_n * fb.axis;
    m.stems.push_back(std::move(stem));
    m.fruit_bodies.push_back(std::move(body));
  }
  if (m.pendulums) FindNeighbours(m.fruits, m.wood, kNeighbourMargin);
}

World::~World() = default;

int World::fruit_count() const { return static_cast<int>(impl_->fruits.size()); }

void World::Impl::ToSolver(FruitBody& f) {
  f.mode = FruitBody::Mode::kSolver;
  f.body->setCollisionFlags(f.body->getCollisionFlags() & ~btCollisionObject::CF_KINEMATIC_OBJECT);
  f.body->forceActivationState(sleeping ? ACTIVE_TAG : DISABLE_DEACTIVATION);
  f.body->setDeactivationTime(0.0);
}

void World::Impl::ToPendulum(FruitBody& f) {
  const btQuaternion q = f.body->getOrientation();
  f.state.q = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
  f.state.w = ToEigen(f.body->getAngularVelocity());
  f.mode = FruitBody::Mode::kPendulum;
  f.rest_s = 0.0;
  // To the solver a pendulum is a kinematic body at rest: it joins no island (a fruit the
  // solver moves nearby wakes no pendulum), is not integrated, and meets only what moves.
  f.body->setCollisionFlags(f.body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  f.body->forceActivationState(ISLAND_SLEEPING);
}

void World::Impl::Place(FruitBody& f) {
  const Eigen::Quaterniond& q = f.state.q;
  const btTransform t(btQuaternion(q.x(), q.y(), q.z(), q.w()), ToBt(f.pendulum.Centre(q)));
  const btVector3 v = ToBt(f.pendulum.Velocity(f.state)), w = ToBt(f.state.w);
  f.body->setWorldTransform(t);
  f.body->setInterpolationWorldTransform(t);
  f.body->setLinearVelocity(v);
  f.body->setAngularVelocity(w);
  f.body->setInterpolationLinearVelocity(v);
  f.body->setInterpolationAngularVelocity(w);
  world.updateSingleAabb(f.body);
}

bool World::Impl::HangsFree(const FruitBody& f, double dt, double share, double gap_scale) const {
  const btQuaternion bq = f.body->getOrientation();
  const Eigen::Vector3d a = f.pendulum.Angles(Eigen::Quaterniond(bq.w(), bq.x(), bq.y(), bq.z()));
  if (std::abs(a.x()) > share * kTwistLimit || std::abs(a.y()) > share * f.bend_limit ||
      std::abs(a.z()) > share * f.bend_limit) {
    return false;
  }
  const Eigen::Vector3d c = ToEigen(f.body->getCenterOfMassPosition());
  const double speed = f.body->getLinearVelocity().length();
  // The gap for closing at `closing` m/s.
  auto gap = [&](double closing) {
    return std::min(gap_scale * (kPendulumGap + 2.0 * closing * dt), 0.5 * kNeighbourMargin);
  };
  if (c.z() - f.radius <= gap(speed)) return false;
  for (int w : f.near_wood) {
    if (SphereCapsuleGap(c, f.radius, wood[static_cast<size_t>(w)]) <= gap(speed)) return false;
  }
  for (int j : f.near_fruit) {
    const btRigidBody& o = *fruits[static_cast<size_t>(j)].body;
    const double between = (c - ToEigen(o.getCenterOfMassPosition())).norm() - f.radius - fruits[static_cast<size_t>(j)].radius;
    if (between <= gap(speed + o.getLinearVelocity().length())) return false;
  }
  return true;
}

void World::Impl::HandOver(double dt) {
  using Mode = FruitBody::Mode;
  const size_t n = fruits.size();
  // Free next step: stepped as a pendulum (moving or at rest).
  free_next.assign(n, 0);
  bool any_free = false;
  for (size_t i = 0; i < n; ++i) {
    const FruitBody& f = fruits[i];
    switch (f.mode) {
      case Mode::kSolver:
        free_next[i] = f.body->isActive() && f.attached && f.swings && f.force.isZero() && f.torque.isZero() &&
                       HangsFree(f, dt, kPendulumReturnShare, 2.0);
        break;
      case Mode::kPendulum:
        free_next[i] = HangsFree(f, dt, kPendulumStopShare, 1.0);
        break;
      case Mode::kResting:
        free_next[i] = 1;
        break;
    }
    any_free = any_free || free_next[i];
  }
  // What the pendulum's own checks do not watch: robot parts, the robot's base and fallen
  // fruit, anything whose bounds meet the fruit's in the broadphase (well before they touch).
  if (any_free) {
    btOverlappingPairCache* cache = world.getPairCache();
    const btBroadphasePair* pairs = cache->getOverlappingPairArrayPtr();
    for (int k = 0; k < cache->getNumOverlappingPairs(); ++k) {
      const auto* a = static_cast<const btCollisionObject*>(pairs[k].m_pProxy0->m_clientObject);
      const auto* b = static_cast<const btCollisionObject*>(pairs[k].m_pProxy1->m_clientObject);
      for (int side = 0; side < 2; ++side, std::swap(a, b)) {
        if (a->getUserIndex() != kFruit) continue;
        const int other = b->getUserIndex();
        const bool watched = other == kWood || other == kPost || other == kWire || other == kGround ||
                             (other == kFruit && fruits[static_cast<size_t>(b->getUserIndex2())].attached);
        if (!watched) free_next[static_cast<size_t>(a->getUserIndex2())] = 0;
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    FruitBody& f = fruits[i];
    if (f.mode != Mode::kSolver && !free_next[i]) {
      ToSolver(f);
    } else if (f.mode == Mode::kSolver && free_next[i]) {
      ToPendulum(f);
    } else if (f.mode == Mode::kPendulum && sleeping) {
      // At rest as long as the solver lets a body rest before it sleeps: it stops.
      const bool slow = f.body->getLinearVelocity().length() < f.body->getLinearSleepingThreshold() &&
                        f.state.w.norm() < f.body->getAngularSleepingThreshold();
      f.rest_s = slow ? f.rest_s + dt : 0.0;
      if (f.rest_s > gDeactivationTime) {
        f.mode = Mode::kResting;
        f.state.w.setZero();
        f.body->setLinearVelocity(btVector3(0, 0, 0));
        f.body->setAngularVelocity(btVector3(0, 0, 0));
      }
    }
  }
}

namespace {
using FruitBody = World::Impl::FruitBody;

// The stem's wrench on the fruit in the last step (force, torque about the anchor) into its
// load, low-passed: the layer fails under a load held for some milliseconds, not under the
// one-step impulse a rigid contact or the stem's stop gives in the solver. The load is split
// about the stem's axis as it lies now (it swings at the anchor, turning with the fruit).
// Returns the failure index's terms: pull, twist, bend.
std::array<double, 3> UpdateLoad(FruitBody& f, const Eigen::Vector3d& force_now, const Eigen::Vector3d& torque_now,
                                 double dt) {
  const double blend = dt / (kStemLoadTimeConstant + dt);
  f.force_lp += blend * (force_now - f.force_lp);
  f.torque_lp += blend * (torque_now - f.torque_lp);
  const Eigen::Vector3d& force = f.force_lp;
  const Eigen::Vector3d& torque = f.torque_lp;
  const Eigen::Vector3d axis = ToEigen(quatRotate(f.body->getOrientation(), ToBt(f.axis)));
  StemLoad& load = f.load;
  load.tension_n = force.dot(axis);
  load.twist_nm = std::abs(torque.dot(axis));
  load.bend_nm = (torque - torque.dot(axis) * axis).norm();
  const double pull = std::max(load.tension_n, 0.0) / f.pull_threshold;
  const double twist = load.twist_nm / f.twist_threshold;
  const double bend = load.bend_nm / f.bend_threshold;
  load.failure_index = pull * pull + twist * twist + bend * bend;
  f.peak.tension_n = std::max(f.peak.tension_n, load.tension_n);
  f.peak.twist_nm = std::max(f.peak.twist_nm, load.twist_nm);
  f.peak.bend_nm = std::max(f.peak.bend_nm, load.bend_nm);
  f.peak.failure_index = std::max(f.peak.failure_index, load.failure_index);
  return {pull, twist, bend};
}

}  // namespace

void World::Step(int steps) {
  const ScopedStage stage(Stage::kPhysics);
  Impl& m = *impl_;
  for (int s = 0; s < steps; ++s) {
    for (auto& f : m.fruits) {
      if (f.force.isZero() && f.torque.isZero()) continue;
      if (f.mode != Impl::FruitBody::Mode::kSolver) m.ToSolver(f);
      f.body->activate(true);
      f.body->applyCentralForce(ToBt(f.force));
      f.body->applyTorque(ToBt(f.torque));
    }
    for (SimRobot* r : m.robots) r->PreStep(time_);
    m.world.stepSimulation(dt_, 0, dt_);
    time_ += dt_;
    auto blew_up = [this](const std::string& what) {
      throw SimError("physics blew up at t = " + std::to_string(time_) + " s: " + what);
    };
    for (SimRobot* r : m.robots) {
      r->PostStep(time_);
      const Eigen::VectorXd q = r->JointPositions(), qd = r->JointVelocities();
      for (int k = 0; k < q.size(); ++k) {
        if (std::isfinite(q[k]) && std::isfinite(qd[k]) && std::abs(qd[k]) <= kRunawayJointSpeed) continue;
        const std::string joint = "robot joint " + r->arm().joints[static_cast<size_t>(r->arm().moving[k])]->name;
        if (!std::isfinite(q[k]) || !std::isfinite(qd[k])) blew_up(joint + " is not finite");
        blew_up(joint + " turns at " + std::to_string(qd[k]) + " rad/s (runaway energy)");
      }
    }
    const Eigen::Vector3d g = ToEigen(m.world.getGravity());
    for (size_t i = 0; i < m.fruits.size(); ++i) {
      auto& f = m.fruits[i];
      using Mode = Impl::FruitBody::Mode;
      if (f.mode == Mode::kResting || (f.mode == Mode::kSolver && !f.body->isActive())) continue;  // not moved
      std::array<double, 3> terms{};
      if (f.mode == Mode::kPendulum) {
        const StemPendulum::Wrench w = f.pendulum.Step(f.state, dt_, g);
        m.Place(f);
        if (!f.state.w.allFinite()) blew_up("fruit " + std::to_string(i) + "'s state is not finite");
        terms = UpdateLoad(f, w.force, w.torque, dt_);
      } else {
        const Eigen::Vector3d com = ToEigen(f.body->getCenterOfMassPosition());
        const Eigen::Vector3d v = ToEigen(f.body->getLinearVelocity());
        if (!com.allFinite() || !v.allFinite()) blew_up("fruit " + std::to_string(i) + "'s state is not finite");
        const bool pushed = !f.force.isZero() || !f.torque.isZero();
        if (!pushed && v.norm() > kRunawayFruitSpeed) {
          blew_up("fruit " + std::to_string(i) + " moves at " + std::to_string(v.norm()) + " m/s (runaway energy)");
        }
        if (!f.attached) continue;  // a fallen fruit's stem carries no load
        // The stem's wrench on the fruit, moved from the centre of mass to the abscission point.
        const Eigen::Vector3d force_now = ToEigen(f.feedback.m_appliedForceBodyB);
        const Eigen::Vector3d torque_com = ToEigen(f.feedback.m_appliedTorqueBodyB);
        terms = UpdateLoad(f, force_now, torque_com + (com - f.anchor).cross(force_now), dt_);
      }
      if (f.load.failure_index >= 1.0) {
        if (f.mode != Mode::kSolver) m.ToSolver(f);
        m.world.removeConstraint(f.stem);
        f.attached = false;
        f.body->activate(true);
        const auto [pull, twist, bend] = terms;
        const char* cause = pull >= twist && pull >= bend ? "pull" : (twist >= bend ? "twist" : "bend");
        detachments_.push_back({static_cast<int>(i), time_, f.load, cause});
      }
    }
    if (m.pendulums) m.HandOver(dt_);
    if (observer_) observer_(time_);
  }
}

namespace {
void CheckIndex(int i, size_t n) {
  if (i < 0 || static_cast<size_t>(i) >= n) {
    throw std::out_of_range("World: fruit index " + std::to_string(i) + " out of range [0, " +
                            std::to_string(n) + ")");
  }
}
}  // namespace

Eigen::Vector3d World::FruitPosition(int i) const {
  CheckIndex(i, impl_->fruits.size());
  return ToEigen(impl_->fruits[i].body->getCenterOfMassPosition());
}

Eigen::Quaterniond World::FruitOrientation(int i) const {
  CheckIndex(i, impl_->fruits.size());
  const btQuaternion q = impl_->fruits[i].body->getOrientation();
  return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
}

Eigen::Vector3d World::FruitVelocity(int i) const {
  CheckIndex(i, impl_->fruits.size());
  return ToEigen(impl_->fruits[i].body->getLinearVelocity());
}

bool World::IsPendulum(int i) const {
  CheckIndex(i, impl_->fruits.size());
  return impl_->fruits[i].mode != Impl::FruitBody::Mode::kSolver;
}

bool World::IsAttached(int i) const {
  CheckIndex(i, impl_->fruits.size());
  return impl_->fruits[i].attached;
}

const StemLoad& World::stem_load(int i) const {
  CheckIndex(i, impl_->fruits.size());
  return impl_->fruits[i].load;
}

const StemLoad& World::stem_peak(int i) const {
  CheckIndex(i, impl_->fruits.size());
  return impl_->fruits[i].peak;
}

void World::SetFruitWrench(int i, const Eigen::Vector3d& f, const Eigen::Vector3d& tau) {
  CheckIndex(i, impl_->fruits.size());
  impl_->fruits[i].force = f;
  impl_->fruits[i].torque = tau;
}

ContactCounts World::CountContacts() const {
  ContactCounts counts;
  btDispatcher& d = impl_->dispatcher;
  for (int k = 0; k < d.getNumManifolds(); ++k) {
    const btPersistentManifold* pm = d.getManifoldByIndexInternal(k);
    bool touching = false;
    for (int j = 0; j < pm->getNumContacts() && !touching; ++j) {
      touching = pm->getContactPoint(j).getDistance() <= 0.0;
    }
    if (!touching) continue;
    int a = pm->getBody0()->getUserIndex();
    int b = pm->getBody1()->getUserIndex();
    if (a != kFruit) std::swap(a, b);
    if (a != kFruit) continue;
    switch (b) {
      case kWood:
      case kPost:
      case kWire:
        ++counts.fruit_wood;
        break;
      case kFruit:
        ++counts.fruit_fruit;
        break;
      case kGround:
        ++counts.fruit_ground;
        break;
      default:
        break;
    }
  }
  return counts;
}

World::Overlaps World::QuerySphere(const Eigen::Vector3d& centre, double radius) const {
  struct Collector : btCollisionWorld::ContactResultCallback {
    explicit Collector(const std::vector<std::vector<int>>& cells) : leaf_cells(cells) {}
    const std::vector<std::vector<int>>& leaf_cells;
    Overlaps hits;
    btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper* a, int, int index_a,
                             const btCollisionObjectWrapper* b, int, int index_b) override {
      if (cp.getDistance() > 0.0) return 0;
      const bool probe_is_a = a->getCollisionObject()->getUserIndex() == 0;
      const btCollisionObject* other = probe_is_a ? b->getCollisionObject() : a->getCollisionObject();
      const int index = other->getUserIndex2();
      const int child = probe_is_a ? index_b : index_a;  // a compound's part
      switch (other->getUserIndex()) {
        case kWood: hits.branches.push_back(index); break;
        case kPost: hits.posts.push_back(index); break;
        case kWire: hits.wires.push_back(index); break;
        case kLeaf: hits.leaves.push_back(leaf_cells[static_cast<size_t>(index)][static_cast<size_t>(child)]); break;
        case kFruit: hits.fruits.push_back(index); break;
        default: break;
      }
      return 0;
    }
  } collector(impl_->leaf_cells);
  collector.m_collisionFilterGroup = kGroupRobot;
  collector.m_collisionFilterMask = kGroupFruit | kGroupFixed | kGroupLeaf;
  btSphereShape sphere(radius);
  btCollisionObject probe;
  probe.setCollisionShape(&sphere);
  probe.setWorldTransform(btTransform(btQuaternion::getIdentity(), ToBt(centre)));
  probe.setUserIndex(0);
  impl_->world.contactTest(&probe, collector);
  Overlaps& h = collector.hits;
  for (auto* v : {&h.branches, &h.posts, &h.wires, &h.leaves, &h.fruits}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  return h;
}

std::vector<double> World::Snapshot() const {
  std::vector<double> out;
  out.reserve(impl_->fruits.size() * 13);
  for (const auto& f : impl_->fruits) {
    const btTransform& t = f.body->getWorldTransform();
    const btQuaternion q = t.getRotation();
    const btVector3 v = f.body->getLinearVelocity();
    const btVector3 w = f.body->getAngularVelocity();
    for (double x : {double(t.getOrigin().x()), double(t.getOrigin().y()), double(t.getOrigin().z()),
                     double(q.x()), double(q.y()), double(q.z()), double(q.w()), double(v.x()),
                     double(v.y()), double(v.z()), double(w.x()), double(w.y()), double(w.z())}) {
      out.push_back(x);
    }
  }
  return out;
}

}  // namespace pomona
