#pragma once

// Internals of World shared with the robot (sim/sim_robot.cc); not part of the public interface.

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <memory>
#include <vector>

#include "sim/stem_pendulum.h"
#include "sim/world.h"

namespace pomona {

class SimRobot;

enum ObjectKind : int { kWood = 1, kPost, kWire, kLeaf, kFruit, kGround, kRobot, kRobotBase };

// Broadphase collision groups. Leaves push nothing, so only robot links (which count leaf
// contacts) are paired with them; fruit-leaf pairs are filtered out before any narrowphase work.
constexpr int kGroupFruit = btBroadphaseProxy::DefaultFilter;
constexpr int kGroupFixed = btBroadphaseProxy::StaticFilter;  // wood, trellis, ground
constexpr int kGroupLeaf = 1 << 6;
constexpr int kGroupRobot = 1 << 7;
constexpr int kMaskFruit = kGroupFruit | kGroupFixed | kGroupRobot;
constexpr int kMaskFixed = kGroupFruit | kGroupRobot;
constexpr int kMaskLeaf = kGroupRobot;
constexpr int kMaskRobot = kGroupFruit | kGroupFixed | kGroupLeaf;

inline btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
inline btTransform ToBt(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), ToBt(Eigen::Vector3d(X.translation())));
}
inline Eigen::Isometry3d ToEigen(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
  X.translation() = ToEigen(t.getOrigin());
  return X;
}

// A transform whose z axis runs from p0 to p1, placed at their midpoint.
inline btTransform AlongSegment(const Segment& s) {
  const Eigen::Vector3d d = (s.p1 - s.p0).normalized();
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d);
  btTransform t;
  t.setOrigin(ToBt(0.5 * (s.p0 + s.p1)));
  t.setRotation(btQuaternion(q.x(), q.y(), q.z(), q.w()));
  return t;
}

struct World::Impl {
  struct FruitBody {
    btRigidBody* body = nullptr;
    btGeneric6DofSpring2Constraint* stem = nullptr;
    btJointFeedback feedback;
    Eigen::Vector3d anchor;
    Eigen::Vector3d axis;  // unit vector from the fruit centre up to the anchor, at rest (fruit frame = W then)
    double pull_threshold = 0.0;   // N
    double twist_threshold = 0.0;  // N m
    double bend_threshold = 0.0;   // N m
    bool attached = true;
    StemLoad load;
    StemLoad peak;
    Eigen::Vector3d force_lp = Eigen::Vector3d::Zero();   // the stem's force on the fruit, low-passed
    Eigen::Vector3d torque_lp = Eigen::Vector3d::Zero();  // and its torque about the anchor
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();
    // Who steps it (physics.hanging_fruit): the solver, or, while it hangs free, its pendulum;
    // a pendulum at rest as long as the solver would let it sleep stops until woken.
    enum class Mode { kSolver, kPendulum, kResting } mode = Mode::kSolver;
    bool swings = false;  // springs on both swing and twist: a pendulum can step it
    StemPendulum pendulum;
    StemPendulum::State state;
    double radius = 0.0;
    double bend_limit = 0.0;  // rad
    double rest_s = 0.0;      // as a pendulum: how long it has moved slower than the sleeping thresholds
    std::vector<int> near_wood;   // indices into Impl::wood: what its reach meets
    std::vector<int> near_fruit;  // fruit whose reach meets its own
  };

  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<SimRobot*> robots;  // stepped with the world, owned by their callers

  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> statics;
  std::vector<std::unique_ptr<btRigidBody>> fruit_bodies;
  std::vector<std::unique_ptr<btGeneric6DofSpring2Constraint>> stems;
  std::vector<FruitBody> fruits;
  std::vector<Segment> wood;  // branches, posts and wires as capsules (a post's cylinder lies inside its capsule)
  bool sleeping = true;
  bool pendulums = true;
  std::vector<char> free_next;  // HandOver's scratch

  // Hanging fruit as pendulums (sim/world.cc). ToSolver and ToPendulum hand fruit f over with
  // its state; Place writes its pendulum's state into its body; HangsFree says whether it may be
  // a pendulum (`share` of its stops, `gap_scale` times the gap); HandOver, after each step,
  // hands every fruit to whoever steps it next.
  void ToSolver(FruitBody& f);
  void ToPendulum(FruitBody& f);
  void Place(FruitBody& f);
  bool HangsFree(const FruitBody& f, double dt, double share, double gap_scale) const;
  void HandOver(double dt);
  std::vector<std::vector<int>> leaf_cells;  // the leaf compound of each cell: its boxes' leaf indices

  ~Impl() {
    for (auto& c : stems) world.removeConstraint(c.get());  // a no-op for broken stems
    for (auto& b : fruit_bodies) world.removeRigidBody(b.get());
    for (auto& b : statics) world.removeRigidBody(b.get());
  }

  btCollisionShape* Keep(btCollisionShape* shape) {
    shapes.emplace_back(shape);
    return shape;
  }

  // keep: whether this takes ownership of `shape` (false for one already kept).
  void AddStatic(btCollisionShape* shape, const btTransform& pose, ObjectKind kind, int index, bool keep = true) {
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, keep ? Keep(shape) : shape);
    info.m_startWorldTransform = pose;
    info.m_friction = 0.8;
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(kind);
    body->setUserIndex2(index);
    if (kind == kLeaf) {
      body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
    }
    if (kind == kLeaf) {
      world.addRigidBody(body.get(), kGroupLeaf, kMaskLeaf);
    } else {
      world.addRigidBody(body.get(), kGroupFixed, kMaskFixed);
    }
    statics.push_back(std::move(body));
  }
};


}  // namespace pomona
