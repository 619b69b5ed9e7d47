#pragma once

// A robot's fixed description: links with collision shapes and masses, joints with origins, axes
// and limits, and kinematic chains between two links. State (joint positions) is passed in, never
// stored: RobotModel is the model, q the data. planning/urdf_loader.h builds one from URDF; sim
// turns one into a Bullet multibody, so the planner and the simulator share one description.

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "common/assets.h"

namespace pomona {

struct CollisionShape {
  enum class Type { kBox, kCylinder, kSphere, kMesh } type = Type::kBox;
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();  // shape frame in the link frame
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: full extents; cylinder: radius, length, 0
                                                   // (along z); sphere: radius, 0, 0
  std::string mesh;                                // kMesh: resolved file path
  Eigen::AlignedBox3d mesh_bounds;                 // kMesh: its vertices' box in the shape frame,
                                                   // scaled (empty when not read)
};

// A visual part of a link: the same geometry kinds, plus a colour.
struct VisualShape {
  CollisionShape geometry;
  Eigen::Vector3f colour = Eigen::Vector3f(0.7f, 0.7f, 0.72f);  // linear RGB
};

struct RobotLink {
  std::string name;
  std::vector<VisualShape> visuals;
  double mass = 0.0;                                         // kg
  Eigen::Isometry3d X_LI = Eigen::Isometry3d::Identity();   // inertial (centre of mass) frame
  Eigen::Vector3d inertia_diagonal = Eigen::Vector3d::Zero();  // kg m^2, in the inertial frame
  std::vector<CollisionShape> collisions;
};

struct RobotJoint {
  enum class Type { kRevolute, kContinuous, kPrismatic, kFixed } type = Type::kFixed;
  std::string name, parent, child;
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  // joint frame in the parent link
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();          // in the joint frame, unit
  double lower = 0.0, upper = 0.0;   // rad or m
  double velocity = 0.0;             // rad/s or m/s
  double effort = 0.0;               // N m or N
  double damping = 0.0;
};

// The joints from one link down to another, in order; `moving` indexes the non-fixed ones (the
// chain's degrees of freedom, in the order of q).
struct KinematicChain {
  std::vector<const RobotJoint*> joints;
  std::vector<int> moving;
  int dof() const { return static_cast<int>(moving.size()); }
};

class RobotModel {
 public:
  RobotModel() = default;
  RobotModel(std::string name, std::map<std::string, RobotLink> links,
             std::vector<RobotJoint> joints)
      : name_(std::move(name)), links_(std::move(links)), joints_(std::move(joints)) {}

  const std::string& name() const { return name_; }
  const std::map<std::string, RobotLink>& links() const { return links_; }
  const std::vector<RobotJoint>& joints() const { return joints_; }
  const RobotLink& link(const std::string& name) const;
  // The link that is no joint's child (the URDF's root); throws std::invalid_argument if none.
  std::string root() const;

  // The chain from `base` down to `tip`; throws std::invalid_argument if tip is not below base.
  KinematicChain Chain(const std::string& base, const std::string& tip) const;

  // Pose of the chain's tip in its base link's frame for joint positions q (size chain.dof()).
  static Eigen::Isometry3d ForwardKinematics(const KinematicChain& chain,
                                             const Eigen::VectorXd& q);
  // Poses of every joint frame's child link along the chain, in the base link's frame.
  static std::vector<Eigen::Isometry3d> LinkPoses(const KinematicChain& chain,
                                                  const Eigen::VectorXd& q);
  // Geometric Jacobian (6 x dof: rows linear velocity, then angular) of the tip origin in the
  // base frame.
  static Eigen::MatrixXd Jacobian(const KinematicChain& chain, const Eigen::VectorXd& q);

 private:
  std::string name_;
  std::map<std::string, RobotLink> links_;
  std::vector<RobotJoint> joints_;
};

// The robot's static parts around the arm, in the arm base frame (each shape's X_LS is its pose
// there): a platform on the ground, the pedestal up to the arm, a bin (floor and four walls) on
// a shelf beside the arm (-x), and the base camera's mast with the camera. `arm_height` is the arm
// base above the ground; `camera_mount` the base camera's position in the ground frame under the
// arm (cameras.base.mount_xyz_m).
struct RobotBase {
  std::vector<CollisionShape> shapes;
  Eigen::AlignedBox3d bin_inside;  // arm base frame
};
RobotBase RobotBaseShapes(double arm_height, const Eigen::Vector3d& camera_mount);

// Pomona's UR5 with its gripper, assets/robots/ur5/ur5.urdf.
inline std::string Ur5UrdfPath() { return AssetPath("robots/ur5/ur5.urdf"); }

}  // namespace pomona
