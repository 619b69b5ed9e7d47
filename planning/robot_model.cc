#include "planning/robot_model.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pomona {
namespace {

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return X;
}

Eigen::Isometry3d JointMotion(const RobotJoint& j, double q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (j.type == RobotJoint::Type::kPrismatic) {
    X.translation() = j.axis * q;
  } else if (j.type != RobotJoint::Type::kFixed) {
    X.linear() = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
  }
  return X;
}

// Collects urdfdom's error messages (it reports through console_bridge) so they can be named in
// the exception instead of being printed.
class ParserMessages : public console_bridge::OutputHandler {
 public:
  ParserMessages() { console_bridge::useOutputHandler(this); }
  ~ParserMessages() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_.empty()) first_ = text;
  }
  const std::string& first() const { return first_; }

 private:
  std::string first_;
};

}  // namespace

RobotModel RobotModel::FromUrdfFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": URDF file not found");
  std::stringstream text;
  text << in.rdbuf();
  return FromUrdfString(text.str(), path, std::filesystem::path(path).parent_path().string());
}

RobotModel RobotModel::FromUrdfString(const std::string& xml, const std::string& source,
                                      const std::string& base_dir) {
  urdf::ModelInterfaceSharedPtr m;
  std::string parser_error;
  {
    ParserMessages messages;
    m = urdf::parseURDF(xml);
    parser_error = messages.first();
  }
  if (!m) {
    throw std::invalid_argument(source + ": not a valid URDF" +
                                (parser_error.empty() ? "" : ": " + parser_error));
  }
  RobotModel model;
  model.name_ = m->getName();
  for (const auto& [name, l] : m->links_) {
    RobotLink link;
    link.name = name;
    if (l->inertial) link.mass = l->inertial->mass;
    for (const auto& c : l->collision_array) {
      if (!c || !c->geometry) continue;
      CollisionShape s;
      s.X_LS = ToIsometry(c->origin);
      switch (c->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*c->geometry);
          s.type = CollisionShape::Type::kBox;
          s.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& y = static_cast<const urdf::Cylinder&>(*c->geometry);
          s.type = CollisionShape::Type::kCylinder;
          s.size = Eigen::Vector3d(y.radius, y.length, 0.0);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto& y = static_cast<const urdf::Sphere&>(*c->geometry);
          s.type = CollisionShape::Type::kSphere;
          s.size = Eigen::Vector3d(y.radius, 0.0, 0.0);
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& y = static_cast<const urdf::Mesh&>(*c->geometry);
          s.type = CollisionShape::Type::kMesh;
          std::string file = y.filename;
          if (file.rfind("file://", 0) == 0) file = file.substr(7);
          const std::filesystem::path p = std::filesystem::path(file).is_absolute()
                                              ? std::filesystem::path(file)
                                              : std::filesystem::path(base_dir) / file;
          if (!std::filesystem::exists(p)) {
            throw std::invalid_argument(source + ": link " + name + ": mesh '" + y.filename +
                                        "' not found (looked for " + p.string() + ")");
          }
          s.mesh = p.string();
          s.size = Eigen::Vector3d(y.scale.x, y.scale.y, y.scale.z);
          break;
        }
      }
      link.collisions.push_back(s);
    }
    model.links_[name] = link;
  }
  for (const auto& [name, j] : m->joints_) {
    RobotJoint joint;
    joint.name = name;
    joint.parent = j->parent_link_name;
    joint.child = j->child_link_name;
    joint.X_PJ = ToIsometry(j->parent_to_joint_origin_transform);
    joint.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
    switch (j->type) {
      case urdf::Joint::REVOLUTE:
        joint.type = RobotJoint::Type::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        joint.type = RobotJoint::Type::kContinuous;
        break;
      case urdf::Joint::PRISMATIC:
        joint.type = RobotJoint::Type::kPrismatic;
        break;
      case urdf::Joint::FIXED:
        joint.type = RobotJoint::Type::kFixed;
        break;
      default:
        throw std::invalid_argument(source + ": joint " + name +
                                    ": only revolute, continuous, prismatic and fixed joints");
    }
    if (joint.type != RobotJoint::Type::kFixed) {
      if (joint.axis.norm() < 1e-9) {
        throw std::invalid_argument(source + ": joint " + name + " has a zero axis");
      }
      joint.axis.normalize();
    }
    if (joint.type == RobotJoint::Type::kRevolute || joint.type == RobotJoint::Type::kPrismatic) {
      if (!j->limits || j->limits->upper <= j->limits->lower) {
        throw std::invalid_argument(source + ": joint " + name + " has no limits");
      }
    }
    if (j->limits) {
      joint.lower = j->limits->lower;
      joint.upper = j->limits->upper;
      joint.velocity = j->limits->velocity;
      joint.effort = j->limits->effort;
    }
    if (joint.type == RobotJoint::Type::kContinuous) {
      joint.lower = -1e9;
      joint.upper = 1e9;
    }
    if (j->dynamics) joint.damping = j->dynamics->damping;
    model.joints_.push_back(joint);
  }
  return model;
}

const RobotLink& RobotModel::link(const std::string& name) const {
  const auto it = links_.find(name);
  if (it == links_.end()) throw std::invalid_argument("robot " + name_ + " has no link " + name);
  return it->second;
}

KinematicChain RobotModel::Chain(const std::string& base, const std::string& tip) const {
  link(base);
  link(tip);
  std::vector<const RobotJoint*> reversed;
  std::string current = tip;
  while (current != base) {
    const RobotJoint* up = nullptr;
    for (const RobotJoint& j : joints_) {
      if (j.child == current) up = &j;
    }
    if (!up) {
      throw std::invalid_argument("robot " + name_ + ": link " + tip + " is not below " + base);
    }
    reversed.push_back(up);
    current = up->parent;
  }
  KinematicChain chain;
  chain.joints.assign(reversed.rbegin(), reversed.rend());
  for (size_t i = 0; i < chain.joints.size(); ++i) {
    if (chain.joints[i]->type != RobotJoint::Type::kFixed) chain.moving.push_back(static_cast<int>(i));
  }
  return chain;
}

std::vector<Eigen::Isometry3d> RobotModel::LinkPoses(const KinematicChain& chain,
                                                     const Eigen::VectorXd& q) {
  if (q.size() != chain.dof()) {
    throw std::invalid_argument("forward kinematics: " + std::to_string(q.size()) +
                                " joint values for a chain of " + std::to_string(chain.dof()));
  }
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  int k = 0;
  for (const RobotJoint* j : chain.joints) {
    const double qi = j->type == RobotJoint::Type::kFixed ? 0.0 : q[k++];
    X = X * j->X_PJ * JointMotion(*j, qi);
    poses.push_back(X);
  }
  return poses;
}

Eigen::Isometry3d RobotModel::ForwardKinematics(const KinematicChain& chain,
                                                const Eigen::VectorXd& q) {
  const std::vector<Eigen::Isometry3d> poses = LinkPoses(chain, q);
  return poses.empty() ? Eigen::Isometry3d::Identity() : poses.back();
}

Eigen::MatrixXd RobotModel::Jacobian(const KinematicChain& chain, const Eigen::VectorXd& q) {
  const std::vector<Eigen::Isometry3d> poses = LinkPoses(chain, q);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, chain.dof());
  const Eigen::Vector3d tip =
      poses.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(poses.back().translation());
  for (int c = 0; c < chain.dof(); ++c) {
    const int i = chain.moving[c];
    const RobotJoint& j = *chain.joints[i];
    // The joint frame pose equals the child pose with the joint's own motion removed; its axis
    // and origin do not change under that motion.
    const Eigen::Isometry3d& X = poses[i];
    const Eigen::Vector3d axis = X.linear() * j.axis;
    if (j.type == RobotJoint::Type::kPrismatic) {
      J.block<3, 1>(0, c) = axis;
    } else {
      J.block<3, 1>(0, c) = axis.cross(tip - X.translation());
      J.block<3, 1>(3, c) = axis;
    }
  }
  return J;
}

std::string Ur5UrdfPath() {
  const char* env = std::getenv("POMONA_ASSET_DIR");
  const std::string dir = env && *env ? env : POMONA_ASSET_DIR;
  return dir + "/robots/ur5/ur5.urdf";
}

}  // namespace pomona
