#include "perception/a3n/rpn_train.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <numeric>

namespace pomona::a3n {

RpnSample MakeRpnSample(const DatasetReader& data, int index, const RpnConfig& config, Rng* rng, int min_pixels) {
  const int size = config.input_size;
  const RgbdFrame f = data.LoadFrame(index, /*with_depth=*/false);
  const int w = f.rgb.width, h = f.rgb.height;
  cv::Mat rgb(h, w, CV_8UC3, const_cast<std::uint8_t*>(f.rgb.data.data()));
  cv::Mat ids(h, w, CV_16UC1, const_cast<std::uint16_t*>(f.instances.data.data()));
  cv::Rect crop(0, 0, w, h);
  bool flip = false;
  double gain[3] = {1, 1, 1}, contrast = 1.0;
  if (rng) {
    const double s = rng->Uniform(0.7, 1.0);
    crop.width = static_cast<int>(w * s);
    crop.height = static_cast<int>(h * s);
    crop.x = rng->UniformInt(0, w - crop.width);
    crop.y = rng->UniformInt(0, h - crop.height);
    flip = rng->Bernoulli(0.5);
    const double brightness = rng->Uniform(0.75, 1.25);
    contrast = rng->Uniform(0.8, 1.2);
    for (double& g : gain) g = brightness * rng->Uniform(0.9, 1.1);
  }
  cv::Mat img, lab;
  cv::resize(rgb(crop), img, {size, size}, 0, 0, cv::INTER_AREA);
  cv::resize(ids(crop), lab, {size, size}, 0, 0, cv::INTER_NEAREST);
  if (flip) {
    cv::flip(img, img, 1);
    cv::flip(lab, lab, 1);
  }
  if (rng) {
    cv::Mat fimg;
    img.convertTo(fimg, CV_32FC3);
    const cv::Scalar mean = cv::mean(fimg);
    std::vector<cv::Mat> ch;
    cv::split(fimg, ch);
    for (int c = 0; c < 3; ++c) ch[static_cast<size_t>(c)] = ((ch[static_cast<size_t>(c)] - mean[c]) * contrast + mean[c]) * gain[c];
    cv::merge(ch, fimg);
    fimg.convertTo(img, CV_8UC3);  // saturates
  }
  RpnSample s;
  s.image = Normalise(torch::from_blob(img.data, {size, size, 3}, torch::kUInt8), config.input_tone);
  const int proto = size / 4;
  std::vector<float> boxes;
  std::vector<int64_t> labels;
  std::vector<torch::Tensor> masks;
  for (const FruitLabel& fl : data.Label(index).fruits) {
    cv::Mat m = lab == fl.id;
    if (cv::countNonZero(m) < min_pixels) continue;
    const cv::Rect r = cv::boundingRect(m);
    cv::Mat small;
    cv::resize(m, small, {proto, proto}, 0, 0, cv::INTER_AREA);
    small.convertTo(small, CV_32F, 1.0 / 255.0);
    boxes.insert(boxes.end(), {static_cast<float>(r.x), static_cast<float>(r.y), static_cast<float>(r.x + r.width),
                               static_cast<float>(r.y + r.height)});
    labels.push_back(0);
    masks.push_back(torch::from_blob(small.data, {proto, proto}, torch::kFloat).clone());
  }
  const int64_t g = static_cast<int64_t>(labels.size());
  s.target.boxes = g ? torch::tensor(boxes).view({g, 4}) : torch::zeros({0, 4});
  s.target.labels = g ? torch::tensor(labels) : torch::zeros({0}, torch::kLong);
  s.target.masks = g ? torch::stack(masks) : torch::zeros({0, proto, proto});
  return s;
}

namespace {

LossTerms Terms(const RpnLosses& l) {
  return {{"total", l.total.item<double>()},
          {"conf", l.conf.item<double>()},
          {"box", l.box.item<double>()},
          {"class", l.cls.item<double>()},
          {"mask", l.mask.item<double>()}};
}

class RpnTask : public TrainingTask {
 public:
  RpnTask(RpnNet net, const DatasetReader& train, const DatasetReader* val, std::vector<int> train_frames,
          std::vector<int> val_frames, const RpnTrainOptions& o)
      : net_(std::move(net)), train_(train), val_(val), frames_(std::move(train_frames)),
        val_frames_(std::move(val_frames)), o_(o) {
    if (val_frames_.size() > static_cast<size_t>(o_.val_frames)) val_frames_.resize(static_cast<size_t>(o_.val_frames));
  }
  torch::nn::Module& Model() override { return *net_; }
  int64_t StepsPerEpoch() const override { return static_cast<int64_t>(frames_.size()) / o_.batch; }

  std::pair<torch::Tensor, LossTerms> Step(int epoch, int64_t step) override {
    if (epoch != order_epoch_) {
      order_ = EpochOrder(frames_.size(), o_.seed, epoch, "rpn_order");
      order_epoch_ = epoch;
    }
    Rng rng = StepRng(o_.seed, epoch, step, "rpn_augment");
    std::vector<torch::Tensor> images;
    std::vector<RpnTarget> targets;
    for (int b = 0; b < o_.batch; ++b) {
      const int frame = frames_[order_[static_cast<size_t>(step * o_.batch + b)]];
      RpnSample s = MakeRpnSample(train_, frame, net_->config(), &rng);
      images.push_back(s.image);
      targets.push_back(s.target);
    }
    const RpnOutput out = net_->forward(torch::stack(images).contiguous(torch::MemoryFormat::ChannelsLast));
    const RpnLosses l = ComputeLosses(out, net_->anchors(), targets, o_.loss_weights);
    return {l.total, Terms(l)};
  }

  LossTerms Validate() override {
    if (!val_ || val_frames_.empty()) return {};
    torch::NoGradGuard guard;
    std::vector<double> sum;
    LossTerms names;
    for (int f : val_frames_) {
      RpnSample s = MakeRpnSample(*val_, f, net_->config(), nullptr);
      const RpnOutput out = net_->forward(s.image.unsqueeze(0).contiguous(torch::MemoryFormat::ChannelsLast));
      names = Terms(ComputeLosses(out, net_->anchors(), {s.target}, o_.loss_weights));
      if (sum.empty()) sum.assign(names.size(), 0.0);
      for (size_t i = 0; i < names.size(); ++i) sum[i] += names[i].second;
    }
    for (size_t i = 0; i < names.size(); ++i) names[i].second = sum[i] / val_frames_.size();
    return names;
  }

  void SaveModel(const std::string& path) override { SaveRpn(net_, path); }

 private:
  RpnNet net_;
  const DatasetReader& train_;
  const DatasetReader* val_;
  std::vector<int> frames_, val_frames_;
  std::vector<size_t> order_;
  int order_epoch_ = -1;
  RpnTrainOptions o_;
};

}  // namespace

std::unique_ptr<TrainingTask> MakeRpnTask(RpnNet net, const DatasetReader& train, const DatasetReader* val,
                                          const std::vector<int>& train_frames, const std::vector<int>& val_frames,
                                          const RpnTrainOptions& options) {
  return std::make_unique<RpnTask>(std::move(net), train, val, train_frames, val_frames, options);
}

}  // namespace pomona::a3n
