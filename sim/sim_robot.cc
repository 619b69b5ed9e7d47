#include "sim/sim_robot.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "sim/renderer.h"
#include "sim/world_impl.h"

namespace pomona {
namespace {

constexpr double kArmKp = 0.3;  // fraction of the position error corrected per step
constexpr double kArmKd = 1.0;
constexpr double kFingerKp = 0.2;
constexpr double kProximalLever = 0.05;  // m, finger joint to the pad's contact
constexpr double kSlipSpeed = 0.02;      // m/s of the fruit relative to the palm

// Where a URDF link lives in the multibody: its Bullet link (-1 = base) and its frame relative
// to that link's centre-of-mass frame.
struct LinkRef {
  int bullet = -1;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
};

// A model link that becomes a Bullet link, with the joint to its parent.
struct PendingLink {
  const RobotJoint* joint;
  const RobotLink* link;
  int parent;
  Eigen::Isometry3d X_pJ;  // joint frame in the parent Bullet link's COM frame
};

}  // namespace

struct SimRobot::Impl {
  // The constructor's steps, in order.
  // Which model links become Bullet links (massless fixed frames fold into their parent); fills
  // `links`.
  std::vector<PendingLink> PlanLinks();
  void BuildMultiBody(const std::vector<PendingLink>& pending, const Eigen::Isometry3d& X_WB, World::Impl& w);
  // One compound collider per Bullet link, shapes placed relative to its COM frame.
  void AddColliders(const std::vector<PendingLink>& pending, World::Impl& w);
  // The arm's joints, a motor on every moving joint, the fingers and their pads' friction.
  void AddMotorsAndFingers(const std::vector<PendingLink>& pending, const KinematicChain& chain, double dt,
                           World::Impl& w);
  // The home pose, gripper open.
  void SetHome(const Eigen::VectorXd& q_home, double dt);
  // Platform, pedestal, bin and camera mast (colliders and visuals); returns the bin's inside.
  Eigen::AlignedBox3d AddStaticParts(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& camera_mount,
                                     World::Impl& w);

  RobotModel model;
  RobotLink static_parts;  // platform, pedestal and bin, for the renderer
  std::unique_ptr<btMultiBody> mb;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors;  // per Bullet link, may be null
  std::vector<std::unique_ptr<btRigidBody>> statics;           // platform, pedestal, bin
  std::map<std::string, LinkRef> links;
  std::vector<int> arm;                    // Bullet links of the 6 arm joints
  std::vector<double> arm_effort;
  struct Finger {
    int proximal = -1, distal = -1;
  };
  std::vector<Finger> fingers;
  std::map<const btCollisionObject*, int> finger_of;  // collider -> finger index
  GripperConfig gripper;
  GripperCommand gripper_command = GripperCommand::kOpen;
  bool closed() const { return gripper_command == GripperCommand::kClose; }
  double step_wood_impulse = 0.0;  // N s of rigid contact on the robot in the last step
  JointTrajectory trajectory;
  double trajectory_start = 0.0;
  bool tracking = false;
  GraspState grasp;
  Eigen::Vector3d last_in_palm = Eigen::Vector3d::Zero();
  int last_fruit = -1;
  Renderer* renderer = nullptr;
  CameraIntrinsics base_k, wrist_k;
  Eigen::Isometry3d X_WC_base = Eigen::Isometry3d::Identity();

  // The model link a robot collider belongs to ("base" for the static parts).
  std::string PartName(const btCollisionObject* o) const {
    const auto* link = btMultiBodyLinkCollider::upcast(o);
    if (!link || link->m_multiBody != mb.get()) return "base";
    for (const auto& [name, ref] : links) {
      if (ref.bullet == link->m_link) return name;
    }
    return "link " + std::to_string(link->m_link);
  }
  Eigen::Isometry3d BulletPose(int b) const {
    return b < 0 ? ToEigen(mb->getBaseCollider()->getWorldTransform())
                 : ToEigen(mb->getLinkCollider(b)->getWorldTransform());
  }
  void SetFingerTargets(double dt) {
    for (const Finger& f : fingers) {
      const double force = gripper.grip_force_n;
      const double open = gripper_command == GripperCommand::kRelease ? gripper.release_angle_rad : gripper.open_angle_rad;
      motors[f.proximal]->setPositionTarget(closed() ? 1.2 : open, kFingerKp);
      motors[f.proximal]->setMaxAppliedImpulse(force * kProximalLever * dt);
      motors[f.distal]->setPositionTarget(closed() ? 0.35 : 0.0, kFingerKp);
      motors[f.distal]->setMaxAppliedImpulse(0.5 * force * kProximalLever * dt);
    }
  }
};

std::vector<PendingLink> SimRobot::Impl::PlanLinks() {
  Impl& m = *this;
  const std::string root = model.root();
  // Pass 1: which URDF links become Bullet links (massless fixed frames fold into their parent).
  std::vector<PendingLink> pending;
  const RobotLink& root_link = model.link(root);
  m.links[root] = {-1, Eigen::Isometry3d(Eigen::Translation3d(-root_link.X_LI.translation()))};
  std::deque<std::string> queue{root};
  while (!queue.empty()) {
    const std::string parent = queue.front();
    queue.pop_front();
    for (const RobotJoint& j : model.joints()) {
      if (j.parent != parent) continue;
      const RobotLink& link = model.link(j.child);
      const LinkRef& p = m.links[parent];
      const Eigen::Isometry3d X_pJ = p.X * j.X_PJ;
      if (j.type == RobotJoint::Type::kFixed && link.mass <= 0.0 && link.collisions.empty()) {
        m.links[j.child] = {p.bullet, X_pJ};
      } else {
        m.links[j.child] = {static_cast<int>(pending.size()),
                            Eigen::Isometry3d(Eigen::Translation3d(-link.X_LI.translation()))};
        pending.push_back({&j, &link, p.bullet, X_pJ});
      }
      queue.push_back(j.child);
    }
  }

  return pending;
}

void SimRobot::Impl::BuildMultiBody(const std::vector<PendingLink>& pending, const Eigen::Isometry3d& X_WB,
                                    World::Impl& w) {
  Impl& m = *this;
  const RobotLink& root_link = model.link(model.root());
  // Pass 2: the multibody.
  auto inertia = [](const RobotLink& l) {
    const Eigen::Vector3d d = l.inertia_diagonal.cwiseMax(1e-6);
    return btVector3(d.x(), d.y(), d.z());
  };
  m.mb = std::make_unique<btMultiBody>(static_cast<int>(pending.size()),
                                       std::max(root_link.mass, 1.0), inertia(root_link), true,
                                       false);
  m.mb->setBaseWorldTransform(ToBt(X_WB * Eigen::Translation3d(root_link.X_LI.translation())));
  for (size_t i = 0; i < pending.size(); ++i) {
    const PendingLink& p = pending[i];
    const Eigen::Quaterniond r(p.X_pJ.linear());
    const btQuaternion parent_to_this = btQuaternion(r.x(), r.y(), r.z(), r.w()).inverse();
    const btVector3 pivot = ToBt(Eigen::Vector3d(p.X_pJ.translation()));
    const btVector3 com = ToBt(Eigen::Vector3d(p.link->X_LI.translation()));
    const double mass = std::max(p.link->mass, 1e-3);
    if (p.joint->type == RobotJoint::Type::kFixed) {
      m.mb->setupFixed(static_cast<int>(i), mass, inertia(*p.link), p.parent, parent_to_this,
                       pivot, com);
    } else if (p.joint->type == RobotJoint::Type::kPrismatic) {
      m.mb->setupPrismatic(static_cast<int>(i), mass, inertia(*p.link), p.parent, parent_to_this,
                           ToBt(p.joint->axis), pivot, com, true);
    } else {
      m.mb->setupRevolute(static_cast<int>(i), mass, inertia(*p.link), p.parent, parent_to_this,
                          ToBt(p.joint->axis), pivot, com, true);
    }
    m.mb->getLink(static_cast<int>(i)).m_jointDamping = p.joint->damping;
  }
  m.mb->finalizeMultiDof();
  m.mb->setHasSelfCollision(false);
  m.mb->setLinearDamping(0.0);
  m.mb->setAngularDamping(0.0);
  w.world.addMultiBody(m.mb.get());

}

void SimRobot::Impl::AddColliders(const std::vector<PendingLink>& pending, World::Impl& w) {
  Impl& m = *this;
  // Colliders: one compound per Bullet link, shapes placed relative to its COM frame.
  std::vector<btCompoundShape*> compounds(pending.size() + 1, nullptr);
  auto compound_of = [&](int b) {
    btCompoundShape*& c = compounds[b + 1];
    if (!c) {
      c = new btCompoundShape();
      m.shapes.emplace_back(c);
    }
    return c;
  };
  for (const auto& [name, ref] : m.links) {
    for (const CollisionShape& s : model.link(name).collisions) {
      btCollisionShape* shape = nullptr;
      switch (s.type) {
        case CollisionShape::Type::kBox: {
          auto* box = new btBoxShape(ToBt(Eigen::Vector3d(0.5 * s.size)));
          box->setMargin(0.001);
          shape = box;
          break;
        }
        case CollisionShape::Type::kCylinder:
          shape = new btCylinderShapeZ(btVector3(s.size.x(), s.size.x(), 0.5 * s.size.y()));
          break;
        case CollisionShape::Type::kSphere:
          shape = new btSphereShape(s.size.x());
          break;
        case CollisionShape::Type::kMesh:
          continue;  // meshes are visual detail here; the shipped robot uses primitives
      }
      m.shapes.emplace_back(shape);
      compound_of(ref.bullet)->addChildShape(ToBt(ref.X * s.X_LS), shape);
    }
  }
  for (int b = -1; b < static_cast<int>(pending.size()); ++b) {
    btCompoundShape* c = compound_of(b);
    bool empty = c->getNumChildShapes() == 0;
    if (empty) {  // Bullet wants a collider on every link; this one touches nothing
      auto* dot = new btSphereShape(0.001);
      m.shapes.emplace_back(dot);
      c->addChildShape(btTransform::getIdentity(), dot);
    }
    auto col = std::make_unique<btMultiBodyLinkCollider>(m.mb.get(), b);
    col->setCollisionShape(c);
    col->setUserIndex(kRobot);
    col->setUserIndex2(b);
    col->setFriction(0.5);
    w.world.addCollisionObject(col.get(), kGroupRobot, empty ? 0 : kMaskRobot);
    if (b < 0) {
      m.mb->setBaseCollider(col.get());
    } else {
      m.mb->getLink(b).m_collider = col.get();
    }
    m.colliders.push_back(std::move(col));
  }

}

void SimRobot::Impl::AddMotorsAndFingers(const std::vector<PendingLink>& pending, const KinematicChain& chain,
                                         double dt, World::Impl& w) {
  Impl& m = *this;
  // Arm joints, fingers, motors.
  for (int i : chain.moving) m.arm.push_back(m.links[chain.joints[i]->child].bullet);
  m.motors.resize(pending.size());
  for (size_t i = 0; i < pending.size(); ++i) {
    if (pending[i].joint->type == RobotJoint::Type::kFixed) continue;
    const double effort = pending[i].joint->effort > 0 ? pending[i].joint->effort : 1.0;
    m.motors[i] = std::make_unique<btMultiBodyJointMotor>(m.mb.get(), static_cast<int>(i), 0.0,
                                                          effort * dt);
    w.world.addMultiBodyConstraint(m.motors[i].get());
  }
  for (size_t i = 0; i < pending.size(); ++i) {
    const std::string& name = pending[i].joint->name;
    if (name.rfind("finger", 0) != 0) continue;
    const size_t k = static_cast<size_t>(name[6] - '0');
    if (m.fingers.size() <= k) m.fingers.resize(k + 1);
    const bool proximal = name.find("proximal") != std::string::npos;
    (proximal ? m.fingers[k].proximal : m.fingers[k].distal) = static_cast<int>(i);
    m.mb->getLinkCollider(static_cast<int>(i))->setFriction(gripper.pad_friction);
    m.finger_of[m.mb->getLinkCollider(static_cast<int>(i))] = static_cast<int>(k);
  }
  for (const Impl::Finger& f : m.fingers) {
    if (f.proximal < 0 || f.distal < 0) {
      throw std::invalid_argument("SimRobot: each finger needs a proximal and a distal joint");
    }
  }

}

void SimRobot::Impl::SetHome(const Eigen::VectorXd& q_home, double dt) {
  Impl& m = *this;
  // Initial state: home pose, gripper open.
  for (int k = 0; k < 6; ++k) {
    m.mb->setJointPos(m.arm[k], q_home[k]);
    m.motors[m.arm[k]]->setPositionTarget(q_home[k], kArmKp);
    m.motors[m.arm[k]]->setVelocityTarget(0.0, kArmKd);
  }
  for (const Impl::Finger& f : m.fingers) m.mb->setJointPos(f.proximal, -0.3);
  m.SetFingerTargets(dt);
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  m.mb->forwardKinematics(scratch_q, scratch_m);
  m.mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);

}

Eigen::AlignedBox3d SimRobot::Impl::AddStaticParts(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& camera_mount,
                                                   World::Impl& w) {
  Impl& m = *this;
  Eigen::AlignedBox3d bin_;
  // The robot's own world: platform, pedestal, bin and camera mast (colliders and visuals).
  const RobotBase base = RobotBaseShapes(X_WB.translation().z(), camera_mount);
  m.static_parts.name = "robot_base_static";
  for (const CollisionShape& shape : base.shapes) {
    btCollisionShape* bt =
        shape.type == CollisionShape::Type::kBox
            ? static_cast<btCollisionShape*>(new btBoxShape(ToBt(Eigen::Vector3d(0.5 * shape.size))))
            : new btCylinderShapeZ(btVector3(shape.size.x(), shape.size.x(), 0.5 * shape.size.y()));
    w.AddStatic(bt, ToBt(X_WB * shape.X_LS), kRobotBase, 0);
    VisualShape v;
    v.geometry = shape;
    v.colour = shape.type == CollisionShape::Type::kBox ? Eigen::Vector3f(0.25f, 0.3f, 0.45f)
                                                        : Eigen::Vector3f(0.5f, 0.5f, 0.52f);
    m.static_parts.visuals.push_back(v);
  }
  bin_.extend(X_WB * base.bin_inside.min());
  // Fruit resting on the bin's contents, up to one large fruit over its rim, are in it too.
  bin_.extend(X_WB * base.bin_inside.max() + Eigen::Vector3d(0, 0, 0.09));
  return bin_;
}


SimRobot::SimRobot(World& world, const RobotModel& model, const Eigen::Isometry3d& X_WB,
                   const GripperConfig& gripper, const Eigen::VectorXd& q_home,
                   const Eigen::Vector3d& camera_mount, const std::string& arm_tip)
    : impl_(new Impl), world_(world), X_WB_(X_WB) {
  Impl& m = *impl_;
  World::Impl& w = world.impl();
  m.model = model;
  m.gripper = gripper;
  arm_ = model.Chain(model.root(), arm_tip);
  if (arm_.dof() != 6 || q_home.size() != 6) {
    throw std::invalid_argument("SimRobot: the chain " + model.root() + " -> " + arm_tip +
                                " must have 6 joints and q_home 6 values");
  }
  const std::vector<PendingLink> pending = m.PlanLinks();
  m.BuildMultiBody(pending, X_WB, w);
  m.AddColliders(pending, w);
  m.AddMotorsAndFingers(pending, arm_, world.dt(), w);
  m.SetHome(q_home, world.dt());
  bin_ = m.AddStaticParts(X_WB, camera_mount, w);
  w.robots.push_back(this);
}

SimRobot::~SimRobot() {
  Impl& m = *impl_;
  World::Impl& w = world_.impl();
  w.robots.erase(std::remove(w.robots.begin(), w.robots.end(), this), w.robots.end());
  for (auto& motor : m.motors) {
    if (motor) w.world.removeMultiBodyConstraint(motor.get());
  }
  for (auto& c : m.colliders) w.world.removeCollisionObject(c.get());
  w.world.removeMultiBody(m.mb.get());
}

Eigen::VectorXd SimRobot::JointPositions() const {
  Eigen::VectorXd q(6);
  for (int k = 0; k < 6; ++k) q[k] = impl_->mb->getJointPos(impl_->arm[k]);
  return q;
}

Eigen::VectorXd SimRobot::JointVelocities() const {
  Eigen::VectorXd qd(6);
  for (int k = 0; k < 6; ++k) qd[k] = impl_->mb->getJointVel(impl_->arm[k]);
  return qd;
}

Eigen::Isometry3d SimRobot::LinkPose(const std::string& link) const {
  const auto it = impl_->links.find(link);
  if (it == impl_->links.end()) throw std::invalid_argument("SimRobot: no link " + link);
  return impl_->BulletPose(it->second.bullet) * it->second.X;
}

void SimRobot::StartTrajectory(const JointTrajectory& trajectory) {
  if (trajectory.times.empty()) throw std::invalid_argument("SimRobot: empty trajectory");
  Impl& m = *impl_;
  m.trajectory = trajectory;
  m.trajectory_start = world_.time();
  m.tracking = true;
}

void SimRobot::Execute(const JointTrajectory& trajectory) {
  ExecuteGuarded(trajectory, std::numeric_limits<double>::infinity());
}

void SimRobot::SetGripper(GripperCommand command, double settle_s) {
  impl_->gripper_command = command;
  impl_->SetFingerTargets(world_.dt());
  world_.Step(static_cast<int>(std::ceil(settle_s / world_.dt())));
}

GraspState SimRobot::grasp_state() const { return impl_->grasp; }

void SimRobot::SetCameras(Renderer* renderer, const CameraIntrinsics& base,
                          const Eigen::Isometry3d& X_WC_base, const CameraIntrinsics& wrist) {
  impl_->renderer = renderer;
  if (renderer) {
    // The arm plus the robot's static parts as one more link, posed at the arm base.
    std::map<std::string, RobotLink> links = impl_->model.links();
    links[impl_->static_parts.name] = impl_->static_parts;
    renderer->SetRobot(RobotModel(impl_->model.name(), links, impl_->model.joints()));
  }
  impl_->base_k = base;
  impl_->X_WC_base = X_WC_base;
  impl_->wrist_k = wrist;
}

RgbdFrame SimRobot::Capture(const std::string& camera) {
  Impl& m = *impl_;
  if (!m.renderer) throw std::logic_error("SimRobot::Capture: no cameras set");
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < world_.fruit_count(); ++i) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = world_.FruitOrientation(i).toRotationMatrix();
    X.translation() = world_.FruitPosition(i);
    poses.push_back(X);
  }
  m.renderer->SetFruitPoses(poses);
  std::map<std::string, Eigen::Isometry3d> links;
  for (const auto& [name, ref] : m.links) links[name] = LinkPose(name);
  links[m.static_parts.name] = X_WB_;
  m.renderer->SetRobotPose(links);
  if (camera == "base") return m.renderer->Render(m.base_k, m.X_WC_base, camera);
  if (camera == "wrist") return m.renderer->Render(m.wrist_k, LinkPose("wrist_camera"), camera);
  if (camera == "overview") {
    // Beside and behind the arm, looking at the tool: a view of the arm at work.
    const Eigen::Vector3d tool = LinkPose("tool0").translation();
    const Eigen::Vector3d eye = X_WB_ * Eigen::Vector3d(1.3, -0.9, 0.5);
    return m.renderer->Render(m.base_k, LookAt(eye, 0.5 * (tool + X_WB_.translation())), camera);
  }
  throw std::invalid_argument("SimRobot: no camera named '" + camera + "'");
}

bool SimRobot::ExecuteGuarded(const JointTrajectory& trajectory, double force_n) {
  StartTrajectory(trajectory);
  Impl& m = *impl_;
  // The servo settles within a few steps of the end (sub-millimetre tracking); 0.05 s to spare.
  const int steps = static_cast<int>(std::ceil((trajectory.duration() + 0.05) / world_.dt()));
  for (int k = 0; k < steps; ++k) {
    world_.Step();
    if (m.step_wood_impulse > force_n * world_.dt()) {
      // Hold here: the servo's target becomes the measured state, at rest.
      m.tracking = false;
      for (int j = 0; j < 6; ++j) {
        m.motors[m.arm[j]]->setPositionTarget(m.mb->getJointPos(m.arm[j]), kArmKp);
        m.motors[m.arm[j]]->setVelocityTarget(0.0, kArmKd);
      }
      return false;
    }
  }
  return true;
}

void SimRobot::PreStep(double time) {
  Impl& m = *impl_;
  if (!m.tracking) return;
  Eigen::VectorXd q, qd;
  m.trajectory.Sample(time - m.trajectory_start, q, qd);
  for (int k = 0; k < 6; ++k) {
    m.motors[m.arm[k]]->setPositionTarget(q[k], kArmKp);
    m.motors[m.arm[k]]->setVelocityTarget(qd[k], kArmKd);
  }
}

void SimRobot::PostStep(double) {
  Impl& m = *impl_;
  World::Impl& w = world_.impl();
  double wood_impulse = 0.0;
  bool leaf = false;
  std::map<int, std::set<int>> fingers_on;  // fruit -> fingers touching it
  for (int k = 0; k < w.dispatcher.getNumManifolds(); ++k) {
    const btPersistentManifold* pm = w.dispatcher.getManifoldByIndexInternal(k);
    const btCollisionObject* a = pm->getBody0();
    const btCollisionObject* b = pm->getBody1();
    if (b->getUserIndex() == kRobot) std::swap(a, b);
    if (a->getUserIndex() != kRobot || b->getUserIndex() == kRobot) continue;
    double impulse = 0.0;
    bool touching = false;
    for (int j = 0; j < pm->getNumContacts(); ++j) {
      const btManifoldPoint& p = pm->getContactPoint(j);
      if (p.getDistance() <= 0.002) touching = true;
      if (p.getDistance() <= 0.0) impulse += p.getAppliedImpulse();
    }
    if (!touching) continue;
    switch (b->getUserIndex()) {
      case kWood:
      case kPost:
      case kWire:
        wood_impulse += impulse;
        if (impulse > contacts_.worst_impulse) {
          contacts_.worst_impulse = impulse;
          contacts_.worst_part = m.PartName(a);
          contacts_.worst_struck = b->getUserIndex() == kWood ? "wood" : (b->getUserIndex() == kPost ? "post" : "wire");
          contacts_.worst_point = ToEigen(pm->getContactPoint(0).getPositionWorldOnA());
          contacts_.worst_time_s = world_.time();
        }
        break;
      case kLeaf:
        leaf = true;
        break;
      case kFruit: {
        const auto f = m.finger_of.find(a);
        if (f != m.finger_of.end()) fingers_on[b->getUserIndex2()].insert(f->second);
        break;
      }
      default:
        break;
    }
  }
  m.step_wood_impulse = wood_impulse;
  if (wood_impulse > 0.0) {
    ++contacts_.wood_steps;
    contacts_.max_wood_impulse = std::max(contacts_.max_wood_impulse, wood_impulse);
  }
  if (leaf) ++contacts_.leaf_steps;

  GraspState g;
  for (const auto& [fruit, fingers] : fingers_on) {
    if (static_cast<int>(fingers.size()) > g.fingers_in_contact) {
      g.fingers_in_contact = static_cast<int>(fingers.size());
      g.fruit = fruit;
    }
  }
  g.holding = m.closed() && g.fingers_in_contact >= 2;
  if (g.holding) {
    const Eigen::Vector3d in_palm =
        LinkPose("gripper_palm").inverse() * world_.FruitPosition(g.fruit);
    g.slipping = m.last_fruit == g.fruit &&
                 (in_palm - m.last_in_palm).norm() / world_.dt() > kSlipSpeed;
    m.last_in_palm = in_palm;
  }
  m.last_fruit = g.holding ? g.fruit : -1;
  m.grasp = g;
}

}  // namespace pomona
