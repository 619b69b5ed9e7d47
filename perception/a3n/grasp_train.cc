#include "perception/a3n/grasp_train.h"

#include <algorithm>
#include <cmath>

#include "common/grasp_geometry.h"

#include "perception/point_cloud.h"

namespace pomona::a3n {

std::vector<GraspSample> ExtractGraspSamples(const DatasetReader& data, const std::vector<int>& frames, int min_points,
                                             const std::function<void(int, int)>& progress, bool with_foliage) {
  std::vector<GraspSample> out;
  int done = 0;
  for (int index : frames) {
    const RgbdFrame f = data.LoadFrame(index);
    const FrameLabel& label = data.Label(index);
    const Eigen::Isometry3d X_CW = f.X_WC.inverse();
    LabelledPixels pixels = SplitPixels(f);
    Points env_C = BackProject(f, pixels.obstacles);
    for (auto& p : env_C) p = X_CW * p;
    Points foliage_C;
    if (with_foliage) {
      foliage_C = VoxelDownsample(BackProject(f, pixels.foliage), kFoliageVoxel);
      for (auto& p : foliage_C) p = X_CW * p;
    }
    for (const FruitLabel& fl : label.fruits) {
      Points fruit = BackProject(f, pixels.fruit[fl.id]);
      if (static_cast<int>(fruit.size()) < min_points) continue;
      GraspSample s;
      s.raw_points = static_cast<int>(fruit.size());
      for (auto& p : fruit) p = X_CW * p;
      s.fruit_C = FruitVoxels(fruit);  // as the net's input is made
      // PrepareGraspPoints filters again (the augmentation adds outliers): it must leave enough.
      if (FruitVoxels(s.fruit_C).size() < kMinFruitVoxels) continue;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& p : s.fruit_C) c += p;
      c /= static_cast<double>(s.fruit_C.size());
      s.env_C = VoxelDownsample(Neighbourhood(env_C, c, 0.3), 0.005);
      s.foliage_C = Neighbourhood(foliage_C, c, 0.3);
      s.centre_C = fl.centre_C;
      s.approach_C = fl.approach_C;
      out.push_back(std::move(s));
    }
    if (progress) progress(++done, static_cast<int>(frames.size()));
  }
  return out;
}

namespace {

class GraspTask : public TrainingTask {
 public:
  GraspTask(GraspNet net, std::vector<GraspSample> train, std::vector<GraspSample> val, const GraspTrainOptions& o)
      : net_(std::move(net)), train_(std::move(train)), val_(std::move(val)), o_(o) {
    if (val_.size() > static_cast<size_t>(o_.val_samples)) val_.resize(static_cast<size_t>(o_.val_samples));
  }
  torch::nn::Module& Model() override { return *net_; }
  int64_t StepsPerEpoch() const override { return static_cast<int64_t>(train_.size()) / o_.batch; }

  std::pair<torch::Tensor, LossTerms> Step(int epoch, int64_t step) override {
    if (epoch != order_epoch_) {
      order_ = EpochOrder(train_.size(), o_.seed, epoch, "grasp_order");
      order_epoch_ = epoch;
    }
    Rng rng = StepRng(o_.seed, epoch, step, "grasp_augment");
    std::vector<const GraspSample*> batch;
    for (int b = 0; b < o_.batch; ++b) batch.push_back(&train_[order_[static_cast<size_t>(step * o_.batch + b)]]);
    const auto l = Losses(batch, &rng);
    return {l.total, Terms(l)};
  }

  LossTerms Validate() override {
    if (val_.empty()) return {};
    torch::NoGradGuard guard;
    std::vector<double> sum(3, 0.0);
    LossTerms t;
    size_t n = 0;
    for (size_t i = 0; i < val_.size(); i += static_cast<size_t>(o_.batch)) {
      std::vector<const GraspSample*> batch;
      for (size_t j = i; j < std::min(val_.size(), i + static_cast<size_t>(o_.batch)); ++j) batch.push_back(&val_[j]);
      t = Terms(Losses(batch, nullptr));
      for (size_t k = 0; k < 3; ++k) sum[k] += t[k].second * batch.size();
      n += batch.size();
    }
    for (size_t k = 0; k < 3; ++k) t[k].second = sum[k] / n;
    return t;
  }

  void SaveModel(const std::string& path) override { SaveGrasp(net_, path); }

 private:
  static LossTerms Terms(const GraspLosses& l) {
    return {{"total", l.total.item<double>()},
            {"centre", l.centre.item<double>()},
            {"orientation", l.orientation.item<double>()}};
  }

  GraspLosses Losses(const std::vector<const GraspSample*>& batch, Rng* rng) {
    std::vector<torch::Tensor> fruit, env, foliage, centre, euler;
    for (const GraspSample* s : batch) {
      std::vector<Eigen::Vector3d> f = s->fruit_C;
      if (rng) {
        const double sigma = rng->Uniform(0.0, 0.003);
        for (auto& p : f) {  // z, y, x: one draw a statement, in an order every compiler keeps
          const double z = rng->Normal(0, sigma), y = rng->Normal(0, sigma);
          p += Eigen::Vector3d(rng->Normal(0, sigma), y, z);
        }
        const double missing = rng->Bernoulli(0.5) ? rng->Uniform(0.0, 0.4) : 0.0;
        const double outliers = rng->Bernoulli(0.3) ? rng->Uniform(0.0, 0.4) : 0.0;
        // Outliers as many as that share of the fruit's raw depth points, as eval's robustness
        // table replaces them before the net's voxels (a share of the voxels is far fewer, and
        // the input filter removes almost all of them).
        f = WithScatteredPoints(Degrade(f, missing, 0.0, *rng),
                                static_cast<int>(std::lround(outliers * s->raw_points)), *rng);
      }
      GraspPoints g = PrepareGraspPoints(f, s->env_C, net_->config(), rng, s->foliage_C);
      if (!g.fruit.defined()) g = PrepareGraspPoints(s->fruit_C, s->env_C, net_->config(), rng, s->foliage_C);  // too few left
      fruit.push_back(g.fruit);
      env.push_back(g.env);
      if (g.foliage.defined()) foliage.push_back(g.foliage);
      // Targets in the view frame: the centre's offset (cm) and the approach's angles.
      const Eigen::Vector3d d = g.R_VC * (s->centre_C - g.centroid_C) * 100.0;
      const std::array<double, 3> e = ApproachEuler(g.R_VC * s->approach_C);
      centre.push_back(torch::tensor({static_cast<float>(d.x()), static_cast<float>(d.y()), static_cast<float>(d.z())}));
      euler.push_back(torch::tensor({static_cast<float>(e[0]), static_cast<float>(e[1]), static_cast<float>(e[2])}));
    }
    const GraspOutput out =
        net_->forward(torch::stack(fruit), torch::stack(env), foliage.empty() ? torch::Tensor() : torch::stack(foliage));
    return ComputeGraspLosses(out, torch::stack(centre), torch::stack(euler));
  }

  GraspNet net_;
  std::vector<GraspSample> train_, val_;
  std::vector<size_t> order_;
  int order_epoch_ = -1;
  GraspTrainOptions o_;
};

}  // namespace

std::unique_ptr<TrainingTask> MakeGraspTask(GraspNet net, std::vector<GraspSample> train, std::vector<GraspSample> val,
                                            const GraspTrainOptions& options) {
  return std::make_unique<GraspTask>(std::move(net), std::move(train), std::move(val), options);
}

}  // namespace pomona::a3n
