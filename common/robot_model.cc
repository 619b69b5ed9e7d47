#include "common/robot_model.h"

#include <cstdlib>
#include <stdexcept>

namespace pomona {
namespace {

Eigen::Isometry3d JointMotion(const RobotJoint& j, double q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (j.type == RobotJoint::Type::kPrismatic) {
    X.translation() = j.axis * q;
  } else if (j.type != RobotJoint::Type::kFixed) {
    X.linear() = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
  }
  return X;
}

}  // namespace

const RobotLink& RobotModel::link(const std::string& name) const {
  const auto it = links_.find(name);
  if (it == links_.end()) throw std::invalid_argument("robot " + name_ + " has no link " + name);
  return it->second;
}

std::string RobotModel::root() const {
  for (const auto& [name, l] : links_) {
    bool child = false;
    for (const RobotJoint& j : joints_) child = child || j.child == name;
    if (!child) return name;
  }
  throw std::invalid_argument("robot " + name_ + " has no root link");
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

RobotBase RobotBaseShapes(double h, const Eigen::Vector3d& camera_mount) {
  RobotBase base;
  auto add = [&](CollisionShape::Type type, const Eigen::Vector3d& centre, const Eigen::Vector3d& size) {
    CollisionShape s;
    s.type = type;
    s.X_LS = Eigen::Isometry3d(Eigen::Translation3d(centre));
    s.size = size;
    base.shapes.push_back(s);
  };
  using T = CollisionShape::Type;
  add(T::kBox, {0.0, -0.25, 0.2 - h}, {1.0, 0.9, 0.4});  // platform, 0.4 m high
  // The pedestal from the platform to just under the arm's base.
  add(T::kCylinder, {0.0, 0.0, 0.5 * (0.4 - h) - 0.04}, {0.08, h - 0.48, 0.0});
  const Eigen::Vector3d bin(-0.4, -0.05, -0.5);  // centre of the bin's floor, left of the arm
  add(T::kBox, bin + Eigen::Vector3d(0, 0, -0.01), {0.4, 0.4, 0.02});
  add(T::kBox, bin + Eigen::Vector3d(0.2, 0, 0.1), {0.02, 0.4, 0.2});
  add(T::kBox, bin + Eigen::Vector3d(-0.2, 0, 0.1), {0.02, 0.4, 0.2});
  add(T::kBox, bin + Eigen::Vector3d(0, 0.2, 0.1), {0.4, 0.02, 0.2});
  add(T::kBox, bin + Eigen::Vector3d(0, -0.2, 0.1), {0.4, 0.02, 0.2});
  base.bin_inside.extend(bin + Eigen::Vector3d(-0.19, -0.19, 0.0));
  base.bin_inside.extend(bin + Eigen::Vector3d(0.19, 0.19, 0.2));
  const Eigen::Vector3d mount = camera_mount - Eigen::Vector3d(0, 0, h);
  const double mast = mount.z() - 0.03 - (0.4 - h);
  if (mast > 0.05) {
    add(T::kCylinder, {mount.x(), mount.y(), 0.5 * (0.4 - h + mount.z() - 0.03)}, {0.025, mast, 0.0});
    add(T::kBox, mount, {0.09, 0.025, 0.025});  // the D435
  }
  return base;
}

}  // namespace pomona
