#pragma once

// The obstacle map the planner plans against: an OctoMap of the non-fruit (and, by default,
// non-foliage) points, world frame. Each frame's points are inserted from the camera's origin,
// so rays also clear the free space they cross.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_set>

#include "perception/point_cloud.h"

namespace octomap {
class OcTree;
}

namespace pomona {

class WorkspaceMap {
 public:
  // resolution: leaf size, m; rays longer than max_range_m only clear free space. A leaf is
  // marked occupied by a frame only where at least `min_points` of its points fall in it (stray
  // flying pixels and speckle do not make obstacles); its other points still clear their rays.
  // With line_points > 0 a leaf with fewer is occupied too when the 3 x 3 x 3 leaves round it
  // hold at least line_points of the frame's points: thin wood, whose points run on through
  // its neighbours two or so to a leaf, where speckle stands alone.
  WorkspaceMap(double resolution, double max_range_m, int min_points = 1, int line_points = 0);
  ~WorkspaceMap();
  WorkspaceMap(const WorkspaceMap&) = delete;
  WorkspaceMap& operator=(const WorkspaceMap&) = delete;

  void Insert(const Points& points_W, const Eigen::Vector3d& origin_W);
  // Marks everything within `radius` of `centre` free (a picked fruit's place).
  void ClearSphere(const Eigen::Vector3d& centre, double radius);
  // Centres of the occupied leaves at the map's resolution (pruned nodes expanded), m, world;
  // thin ones (Thin()) within `spare_radius` of `spare` left out (a pick's target: the twigs a
  // fruit hangs among).
  Points OccupiedCentres(const Eigen::Vector3d& spare = Eigen::Vector3d::Zero(), double spare_radius = 0.0) const;
  // The points (world) that lie in occupied leaves, in their order; not in those Thin() holds
  // (twigs' points turn the classical grasp estimator's approaches the wrong way).
  Points InOccupied(const Points& points_W) const;
  // Whether any ray or point has reached the leaf holding p (world): false for unseen space.
  bool Observed(const Eigen::Vector3d& p_W) const;
  // Whether the leaf holding p was made occupied by the line_points rule alone (thin wood).
  bool Thin(const Eigen::Vector3d& p_W) const;
  double resolution() const { return resolution_; }
  // Writes the OctoMap binary format (.bt) atomically; throws std::runtime_error on failure.
  void Write(const std::string& path) const;

 private:
  double resolution_, max_range_;
  int min_points_;
  int line_points_;
  std::unique_ptr<octomap::OcTree> tree_;
  std::unordered_set<std::uint64_t> thin_;  // packed keys of the leaves Thin() holds
};

}  // namespace pomona
