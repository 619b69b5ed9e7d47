#include "episode/reachability.h"

#include "planning/pick_geometry.h"
#include "episode/scene_points.h"

namespace pomona {

Reachability::Reachability(const RobotModel& model, const Orchard& orchard, const Eigen::Isometry3d& X_WB,
                           const RobotBase& base, double resolution, double padding, double gripper_open)
    : coarse_(model, padding, "tool0", gripper_open),
      fine_(model, 0.0, "tool0", gripper_open),
      points_(ObstaclePointsInBase(orchard, X_WB, 0.5 * resolution)),
      fine_points_(ObstaclePointsInBase(orchard, X_WB, 0.5 * kFineResolution)),
      resolution_(resolution),
      padding_(padding) {
  for (const CollisionShape& shape : base.shapes) {
    coarse_.AddShape(shape);
    fine_.AddShape(shape);
  }
}

Reachability::Result Reachability::Check(const Eigen::Vector3d& c, const Eigen::Vector3d& a, double r,
                                         const Vector6d& seed) {
  Result out;
  const PickPoses poses = PickPosesFor(c, a, r, VoxelMargin(resolution_, padding_));
  coarse_.SetObstaclePoints(points_, resolution_, poses.allowed);
  for (const Vector6d& q : ik_.Solve(poses.pre_grasp, seed)) out.pre_grasp = out.pre_grasp || coarse_.IsValid(q);
  if (!out.pre_grasp) return out;
  const PickPoses at = PickPosesFor(c, a, r, VoxelMargin(kFineResolution, 0.0), 0.0);
  std::vector<Eigen::Vector3d> near;
  for (const Eigen::Vector3d& p : fine_points_) {
    if ((p - c).norm() < kNeighbourhood) near.push_back(p);
  }
  fine_.SetObstaclePoints(near, kFineResolution, at.allowed);
  for (const Vector6d& q : ik_.Solve(at.grasp, seed)) out.grasp = out.grasp || fine_.IsValid(q);
  return out;
}

}  // namespace pomona
