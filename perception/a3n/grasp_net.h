#pragma once

// A3N's geometry-aware grasp estimator: two PointNet subnets, one on the fruit's points and one
// on the non-fruit points within 0.3 m of it. Each: a 3 x 3 input transform net, a shared MLP to
// 64, a 64 x 64 feature transform net, two more shared layers to m (256), max-pool. The two
// 256-vectors are concatenated (512) -> three fully connected layers -> the fruit centre's offset
// from the fruit points' centroid (x, y, z, in cm, camera axes) and the grasp orientation as the
// Euler angles (alpha, beta, gamma) limited to [-pi/4, pi/4] by a scaled tanh.
// With foliage_points > 0 a third PointNet of the same shape takes the foliage points within
// 0.3 m (the leaves, which the paper's second subnet does not get here: where they are is where
// wood the camera cannot see may hide), and the head takes the three vectors (768).
//
// Inputs are in the view frame V of the fruit: origin at the fruit points' centroid, z along the
// line of sight to it, x perpendicular to z and the camera's y (so V is the camera frame for a
// fruit at the image centre); decimetres; both sets voxel-resampled (5 mm), then sampled to a
// fixed count. The outputs are in V too: a free line of sight (the ground truth's usual answer)
// is the angles (0, 0) wherever the fruit is in the image. The estimator turns them back into the
// camera frame (and the paper's camera-frame angles).

#include <torch/torch.h>

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "common/rng.h"

namespace pomona::a3n {

struct GraspConfig {
  int fruit_points = 256;
  int env_points = 256;
  int features = 256;  // m
  int foliage_points = 0;  // 0: the paper's two subnets; else the foliage subnet's point count

  std::string ToJson() const;
  static GraspConfig FromJson(const std::string& text);  // throws std::invalid_argument
  void Validate() const;
};

struct GraspOutput {
  torch::Tensor centre_cm;  // [B, 3] offset of the centre from the fruit centroid, cm, view frame
  torch::Tensor euler;      // [B, 3] rad, in [-pi/4, pi/4], of the approach in the view frame
  torch::Tensor feature_transforms;  // [S, B, 64, 64] (S subnets), for the orthogonality regulariser
};

class PointNetImpl : public torch::nn::Module {
 public:
  explicit PointNetImpl(int features);
  // points [B, 3, N] -> global feature [B, m]; `transform` gets the 64 x 64 feature transform.
  torch::Tensor forward(torch::Tensor points, torch::Tensor* transform = nullptr);

 private:
  torch::nn::Sequential input_tnet_{nullptr}, input_tnet_fc_{nullptr}, feature_tnet_{nullptr},
      feature_tnet_fc_{nullptr}, mlp1_{nullptr}, mlp2_{nullptr};
};
TORCH_MODULE(PointNet);

class GraspNetImpl : public torch::nn::Module {
 public:
  explicit GraspNetImpl(const GraspConfig& config);
  // [B, 3, Nf], [B, 3, Ne], and [B, 3, Nl] when config().foliage_points > 0 (else unused).
  GraspOutput forward(torch::Tensor fruit, torch::Tensor env, torch::Tensor foliage = {});
  const GraspConfig& config() const { return config_; }

 private:
  GraspConfig config_;
  PointNet fruit_net_{nullptr}, env_net_{nullptr}, foliage_net_{nullptr};
  torch::nn::Sequential head_{nullptr};
};
TORCH_MODULE(GraspNet);

// A net with a foliage subnet of `foliage_points` grown from `base` (which has none): every
// weight of base copied, the new subnet's random, and the head's inputs from it zero, so that
// it answers as base does until trained.
GraspNet WithFoliage(GraspNet base, int foliage_points);

// One fruit, ready for the network: both point sets in its view frame, decimetres, [3, N].
struct GraspPoints {
  torch::Tensor fruit, env, foliage;  // foliage: only for a net with a foliage subnet
  Eigen::Vector3d centroid_C = Eigen::Vector3d::Zero();  // m
  Eigen::Matrix3d R_VC = Eigen::Matrix3d::Identity();    // camera axes -> view axes
};

// The view frame's rotation for a fruit whose points' centroid is p_C (camera frame).
Eigen::Matrix3d ViewRotation(const Eigen::Vector3d& p_C);

constexpr size_t kMinFruitVoxels = 10;

// The fruit points the net sees: 5 mm voxels of those WithoutSparseOutliers keeps, a point
// needing 4 round it (itself included); a set that leaves fewer than kMinFruitVoxels that way
// (a sparse, far fruit) is filtered needing 2. (Held-out, committed weights, 40 % outliers:
// needing 2 gave 2.05 cm centre RMSE over all distances, most of it from fruit 1.25 - 1.8 m
// away whose depth noise thins the surface to the outliers' density.)
std::vector<Eigen::Vector3d> FruitVoxels(const std::vector<Eigen::Vector3d>& fruit_C);

// Camera-frame points (m) -> network input. With `rng`, the resampling is random (training);
// without, evenly strided (deterministic). Returns an undefined `fruit` when fewer than
// kMinFruitVoxels are left of the fruit points (FruitVoxels). With no environment (or foliage)
// points at all, that set is the centroid repeated. Foliage: kFoliageVoxel voxels, for a config
// with foliage_points > 0.
GraspPoints PrepareGraspPoints(const std::vector<Eigen::Vector3d>& fruit_C,
                               const std::vector<Eigen::Vector3d>& env_C, const GraspConfig& config,
                               Rng* rng = nullptr, const std::vector<Eigen::Vector3d>& foliage_C = {});

// Smooth-L1 losses: centre (cm) weight 1.0, orientation (rad) weight 2.0, plus 1e-3 of the
// feature transforms' distance from orthogonal.
struct GraspLosses {
  torch::Tensor total, centre, orientation;
};
GraspLosses ComputeGraspLosses(const GraspOutput& out, const torch::Tensor& centre_cm, const torch::Tensor& euler);

// The approach (unit, camera frame) of the paper's Euler angles: Rx(alpha) Ry(beta) z.
Eigen::Vector3d ApproachFromEuler(double alpha, double beta);

void SaveGrasp(GraspNet& net, const std::string& path);
GraspNet LoadGrasp(const std::string& path);  // throws std::runtime_error naming the file

}  // namespace pomona::a3n
