#include "perception/a3n/grasp_net.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "perception/a3n/model_file.h"
#include "perception/grasp_estimator.h"
#include "perception/point_cloud.h"

namespace pomona::a3n {

namespace nn = torch::nn;
using torch::Tensor;

std::string GraspConfig::ToJson() const {
  return nlohmann::json{{"kind", "a3n_grasp"},
                        {"fruit_points", fruit_points},
                        {"env_points", env_points},
                        {"features", features},
                        {"foliage_points", foliage_points}}
      .dump();
}

GraspConfig GraspConfig::FromJson(const std::string& text) {
  GraspConfig c;
  try {
    const auto j = nlohmann::json::parse(text);
    if (j.value("kind", "") != "a3n_grasp") throw std::invalid_argument("not an A3N grasp config");
    c.fruit_points = j.at("fruit_points").get<int>();
    c.env_points = j.at("env_points").get<int>();
    c.features = j.at("features").get<int>();
    c.foliage_points = j.value("foliage_points", 0);  // absent in files written before it
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("grasp config: ") + e.what());
  }
  c.Validate();
  return c;
}

void GraspConfig::Validate() const {
  if (fruit_points < 16 || fruit_points > 8192 || env_points < 16 || env_points > 8192 || features < 16 ||
      features > 4096) {
    throw std::invalid_argument("grasp config: point counts must lie in [16, 8192] and features in [16, 4096]");
  }
  if (foliage_points != 0 && (foliage_points < 16 || foliage_points > 8192)) {
    throw std::invalid_argument("grasp config: foliage_points must be 0 (no foliage subnet) or in [16, 8192]");
  }
}

namespace {

nn::Sequential SharedMlp(std::vector<int64_t> widths) {
  nn::Sequential s;
  for (size_t i = 1; i < widths.size(); ++i) {
    s->push_back(nn::Conv1d(nn::Conv1dOptions(widths[i - 1], widths[i], 1)));
    s->push_back(nn::BatchNorm1d(widths[i]));
    s->push_back(nn::Functional(torch::relu));
  }
  return s;
}

nn::Sequential Fc(std::vector<int64_t> widths, int64_t out) {
  nn::Sequential s;
  for (size_t i = 1; i < widths.size(); ++i) {
    s->push_back(nn::Linear(widths[i - 1], widths[i]));
    s->push_back(nn::BatchNorm1d(widths[i]));
    s->push_back(nn::Functional(torch::relu));
  }
  auto last = nn::Linear(widths.back(), out);
  {
    torch::NoGradGuard g;  // transform nets start at the identity
    last->weight.zero_();
    last->bias.zero_();
  }
  s->push_back(last);
  return s;
}

// A transform net's k x k matrix: identity + the regressed residual.
Tensor Transform(nn::Sequential& conv, nn::Sequential& fc, const Tensor& x, int64_t k) {
  Tensor f = std::get<0>(conv->forward(x).max(2));
  return fc->forward(f).view({-1, k, k}) + torch::eye(k, x.options()).unsqueeze(0);
}

}  // namespace

PointNetImpl::PointNetImpl(int features) {
  input_tnet_ = register_module("input_tnet", SharedMlp({3, 64, 128, 256}));
  input_tnet_fc_ = register_module("input_tnet_fc", Fc({256, 128}, 9));
  mlp1_ = register_module("mlp1", SharedMlp({3, 64}));
  feature_tnet_ = register_module("feature_tnet", SharedMlp({64, 64, 128, 256}));
  feature_tnet_fc_ = register_module("feature_tnet_fc", Fc({256, 128}, 64 * 64));
  mlp2_ = register_module("mlp2", SharedMlp({64, 128, features}));
}

Tensor PointNetImpl::forward(Tensor x, Tensor* transform) {
  const Tensor t3 = Transform(input_tnet_, input_tnet_fc_, x, 3);
  x = mlp1_->forward(torch::bmm(t3.transpose(1, 2), x));
  const Tensor t64 = Transform(feature_tnet_, feature_tnet_fc_, x, 64);
  x = torch::bmm(t64.transpose(1, 2), x);
  if (transform) *transform = t64;
  return std::get<0>(mlp2_->forward(x).max(2));
}

GraspNetImpl::GraspNetImpl(const GraspConfig& config) : config_(config) {
  config_.Validate();
  fruit_net_ = register_module("fruit_net", PointNet(config_.features));
  env_net_ = register_module("env_net", PointNet(config_.features));
  const int subnets = config_.foliage_points > 0 ? 3 : 2;
  if (subnets == 3) foliage_net_ = register_module("foliage_net", PointNet(config_.features));
  head_ = nn::Sequential(nn::Linear(subnets * config_.features, 256), nn::BatchNorm1d(256), nn::Functional(torch::relu),
                         nn::Linear(256, 128), nn::BatchNorm1d(128), nn::Functional(torch::relu),
                         nn::Linear(128, 6));
  register_module("head", head_);
}

GraspOutput GraspNetImpl::forward(Tensor fruit, Tensor env, Tensor foliage) {
  GraspOutput out;
  Tensor tf, te, tl;
  std::vector<Tensor> features = {fruit_net_->forward(fruit, &tf), env_net_->forward(env, &te)};
  std::vector<Tensor> transforms = {tf, te};
  if (foliage_net_) {
    if (!foliage.defined()) throw std::invalid_argument("grasp net: this net needs the foliage points");
    features.push_back(foliage_net_->forward(foliage, &tl));
    transforms.push_back(tl);
  }
  const Tensor y = head_->forward(torch::cat(features, 1));
  out.centre_cm = y.narrow(1, 0, 3);
  out.euler = torch::tanh(y.narrow(1, 3, 3)) * (M_PI / 4.0);
  out.feature_transforms = torch::stack(transforms);
  return out;
}

GraspNet WithFoliage(GraspNet base, int foliage_points) {
  GraspConfig c = base->config();
  if (c.foliage_points > 0) throw std::invalid_argument("grasp net: it has a foliage subnet already");
  c.foliage_points = foliage_points;
  GraspNet net(c);
  torch::NoGradGuard guard;
  const auto from = base->named_parameters(), from_buffers = base->named_buffers();
  for (auto& p : net->named_parameters()) {
    if (p.key() == "head.0.weight") {  // [256, 3m]: base's [256, 2m] first, the foliage's zero
      p.value().zero_();
      p.value().narrow(1, 0, 2 * c.features).copy_(from[p.key()]);
    } else if (from.contains(p.key())) {
      p.value().copy_(from[p.key()]);
    }
  }
  for (auto& b : net->named_buffers()) {
    if (from_buffers.contains(b.key())) b.value().copy_(from_buffers[b.key()]);
  }
  return net;
}

namespace {

// `n` of `points` (camera frame, m) relative to `c` in the axes of R, in dm, as a [3, n] tensor.
Tensor Sample(const Points& points, const Eigen::Vector3d& c, const Eigen::Matrix3d& R, int n, Rng* rng) {
  Tensor t = torch::empty({3, n});
  auto a = t.accessor<float, 2>();
  const int have = static_cast<int>(points.size());
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d p = c;
    if (have > 0) {
      const int j = rng ? rng->UniformInt(0, have - 1) : static_cast<int>(static_cast<int64_t>(i) * have / n);
      p = points[static_cast<size_t>(j)];
    }
    const Eigen::Vector3d v = R * (p - c) * 10.0;
    for (int k = 0; k < 3; ++k) a[k][i] = static_cast<float>(v[k]);
  }
  return t;
}

}  // namespace

Points FruitVoxels(const Points& fruit_C) {
  Points v = VoxelDownsample(WithoutSparseOutliers(fruit_C, 0.005, 0.15, 4), 0.005);
  if (v.size() < kMinFruitVoxels) v = VoxelDownsample(WithoutSparseOutliers(fruit_C, 0.005, 0.15, 2), 0.005);
  return v;
}

GraspPoints PrepareGraspPoints(const std::vector<Eigen::Vector3d>& fruit_C, const std::vector<Eigen::Vector3d>& env_C,
                               const GraspConfig& config, Rng* rng, const std::vector<Eigen::Vector3d>& foliage_C) {
  GraspPoints g;
  const Points fruit = FruitVoxels(fruit_C);
  if (fruit.size() < kMinFruitVoxels) return g;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : fruit) c += p;
  g.centroid_C = c / static_cast<double>(fruit.size());
  g.R_VC = ViewRotation(g.centroid_C);
  g.fruit = Sample(fruit, g.centroid_C, g.R_VC, config.fruit_points, rng);
  g.env = Sample(VoxelDownsample(env_C, 0.005), g.centroid_C, g.R_VC, config.env_points, rng);
  if (config.foliage_points > 0) {
    g.foliage = Sample(VoxelDownsample(foliage_C, kFoliageVoxel), g.centroid_C, g.R_VC, config.foliage_points, rng);
  }
  return g;
}

Eigen::Matrix3d ViewRotation(const Eigen::Vector3d& p_C) {
  const Eigen::Vector3d z = p_C.normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = z.cross(x).transpose();
  R.row(2) = z.transpose();
  return R;
}

GraspLosses ComputeGraspLosses(const GraspOutput& out, const Tensor& centre_cm, const Tensor& euler) {
  GraspLosses l;
  l.centre = torch::smooth_l1_loss(out.centre_cm, centre_cm);
  l.orientation = torch::smooth_l1_loss(out.euler, euler);
  const Tensor t = out.feature_transforms.flatten(0, 1);  // [2B, 64, 64]
  const Tensor ortho = (torch::bmm(t, t.transpose(1, 2)) - torch::eye(64).unsqueeze(0)).pow(2).sum({1, 2}).mean();
  l.total = 1.0 * l.centre + 2.0 * l.orientation + 1e-3 * ortho;
  return l;
}

Eigen::Vector3d ApproachFromEuler(double alpha, double beta) {
  return {std::sin(beta), -std::sin(alpha) * std::cos(beta), std::cos(alpha) * std::cos(beta)};
}

void SaveGrasp(GraspNet& net, const std::string& path) { SaveModelFile(*net, net->config().ToJson(), path); }

GraspNet LoadGrasp(const std::string& path) { return LoadModelFile<GraspNet, GraspConfig>(path, "grasp"); }

}  // namespace pomona::a3n
