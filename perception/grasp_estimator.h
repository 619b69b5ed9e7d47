#pragma once

// Grasp estimators: a fruit's points and the obstacle points near it -> its centre and the
// gripper's approach direction.
//   OracleGraspEstimator: the simulator's ground truth for the detection's instance (RgbdFrame::
//     truth), with optional Gaussian noise on the centre and the approach's tilt.
//   ClassicalGraspEstimator: a RANSAC sphere fit to the fruit's points (radius within apple
//     sizes, centre behind the visible surface), refined by least squares on the inliers; the
//     approach is the one of ApproachCandidates (within 45 deg of the line of sight) whose
//     gripper cylinder keeps the most clearance from the obstacle points, by the same rule as
//     the ground truth (common/grasp_geometry.h).

#include <Eigen/Core>

#include "common/rgbd_frame.h"
#include "common/rng.h"
#include "perception/point_cloud.h"
#include "perception/types.h"

namespace pomona {

constexpr double kFoliageVoxel = 0.01;  // m: the voxels of foliage points (where leaves are, not their shape)

struct GraspInput {
  const RgbdFrame* frame = nullptr;
  const Detection* detection = nullptr;
  Points fruit_W;      // the detection's points, m, world
  Points obstacles_W;  // obstacle points within 0.3 m of the fruit, m, world
  Points foliage_W;    // foliage points within 0.3 m of it (for estimators that use them)
};

class GraspEstimator {
 public:
  virtual ~GraspEstimator() = default;
  virtual GraspEstimate Estimate(const GraspInput& input) = 0;
  // The estimates of several fruit, in their order: Estimate on each, unless an estimator does
  // them together faster (a network, batched).
  virtual std::vector<GraspEstimate> EstimateAll(const std::vector<GraspInput>& inputs) {
    std::vector<GraspEstimate> out;
    for (const GraspInput& in : inputs) out.push_back(Estimate(in));
    return out;
  }
  // Whether it reads GraspInput::foliage_W (callers may leave it empty otherwise).
  virtual bool UsesFoliage() const { return false; }
};

class OracleGraspEstimator : public GraspEstimator {
 public:
  OracleGraspEstimator(double centre_noise_m, double angle_noise_deg, std::uint64_t seed);
  GraspEstimate Estimate(const GraspInput& input) override;

 private:
  double centre_noise_m_, angle_noise_rad_;
  Rng rng_;
};

class ClassicalGraspEstimator : public GraspEstimator {
 public:
  GraspEstimate Estimate(const GraspInput& input) override;
};

// The obstacle points that can touch a gripper cylinder (common/grasp_geometry.h) to a fruit at
// `centre` with `radius` seen along the unit `sight`: those in front of the plane through the
// centre across the sight line (every cylinder, tilted up to 45 deg, stays in front of it; behind
// it lie the flying pixels of the fruit's silhouette), and more than 1 cm from the fruit's surface
// (its glossy highlight and shaded rim are not fruit-coloured).
Points CylinderObstacles(const Points& obstacles, const Eigen::Vector3d& centre, double radius,
                         const Eigen::Vector3d& sight);
// The clearance (m) of the gripper cylinder along the unit approach d to that fruit from the
// nearest of `points`; it may stop at any value under `below` once it is known to be under it.
double CylinderClearance(const Points& points, const Eigen::Vector3d& centre, double radius, const Eigen::Vector3d& d,
                         double below = -1e9);

// Fills `euler`, `view_distance_m`, `camera` and `camera_W` of an estimate from its frame.
void DescribeView(const RgbdFrame& frame, GraspEstimate& estimate);

}  // namespace pomona
