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

std::string AssetPath(const std::string& relative) {
  const char* env = std::getenv("POMONA_ASSET_DIR");
  const std::string dir = env && *env ? env : POMONA_ASSET_DIR;
  return dir + "/" + relative;
}

}  // namespace pomona
