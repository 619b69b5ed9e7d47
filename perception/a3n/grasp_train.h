#pragma once

// Training the grasp network on a Pomona dataset: per labelled fruit, its mask's depth points
// and the obstacle depth points within 0.3 m (IsGraspObstacle; camera frame, 5 mm voxels), with the true centre
// and Euler angles. Augmentation: extra depth noise (0 - 3 mm), random removal of up to 40 % of
// the fruit points, up to 40 % of them replaced by outliers around the fruit. For a net with a
// foliage subnet, the leaves' depth points within 0.3 m too (kFoliageVoxel voxels).

#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "perception/a3n/dataset.h"
#include "perception/a3n/evaluation.h"
#include "perception/a3n/grasp_net.h"
#include "perception/a3n/training.h"

namespace pomona::a3n {

struct GraspSample {
  std::vector<Eigen::Vector3d> fruit_C, env_C, foliage_C;  // m, camera frame (foliage_C: when asked for)
  Eigen::Vector3d centre_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d approach_C = Eigen::Vector3d::UnitZ();  // unit, the true approach
  int raw_points = 0;  // the fruit's depth points before the voxels of fruit_C
};

// The samples of the given frames (fruit with at least `min_points` depth pixels); `progress`
// after each frame; foliage_C only `with_foliage`.
std::vector<GraspSample> ExtractGraspSamples(const DatasetReader& data, const std::vector<int>& frames,
                                             int min_points = 30,
                                             const std::function<void(int, int)>& progress = {},
                                             bool with_foliage = false);

struct GraspTrainOptions {
  int batch = 32;
  std::uint64_t seed = 1;
  int val_samples = 1024;
};

std::unique_ptr<TrainingTask> MakeGraspTask(GraspNet net, std::vector<GraspSample> train, std::vector<GraspSample> val,
                                            const GraspTrainOptions& options);

}  // namespace pomona::a3n
