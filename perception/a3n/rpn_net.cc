#include "perception/a3n/rpn_net.h"

#include "perception/a3n/model_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace pomona::a3n {

namespace nn = torch::nn;
using torch::Tensor;

// ---------------------------------------------------------------------------------------- config

std::string RpnConfig::ToJson() const {
  nlohmann::json j{{"kind", "a3n_rpn"},           {"backbone", backbone},
                   {"width", width},              {"input_size", input_size},
                   {"prototypes", prototypes},    {"proto_source", proto_source},
                   {"classes", classes},          {"neck_channels", neck_channels}};
  if (input_tone > 0) j["input_tone"] = input_tone;
  return j.dump();
}

RpnConfig RpnConfig::FromJson(const std::string& text) {
  RpnConfig c;
  try {
    const auto j = nlohmann::json::parse(text);
    if (j.value("kind", "") != "a3n_rpn") throw std::invalid_argument("not an A3N RPN config");
    c.backbone = j.at("backbone").get<std::string>();
    c.width = j.at("width").get<double>();
    c.input_size = j.at("input_size").get<int>();
    c.prototypes = j.at("prototypes").get<int>();
    c.proto_source = j.at("proto_source").get<std::string>();
    c.classes = j.at("classes").get<int>();
    c.neck_channels = j.at("neck_channels").get<int>();
    c.input_tone = j.value("input_tone", 0.0);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("RPN config: ") + e.what());
  }
  c.Validate();
  return c;
}

void RpnConfig::Validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("RPN config: " + what); };
  if (backbone != "mobilenet_v2" && backbone != "resnet50")
    fail("backbone '" + backbone + "' (use mobilenet_v2 or resnet50)");
  if (proto_source != "panet" && proto_source != "c3")
    fail("proto_source '" + proto_source + "' (use panet or c3)");
  if (!(width > 0.1 && width <= 4.0)) fail("width " + std::to_string(width) + " out of (0.1, 4]");
  if (input_size < 64 || input_size > 2048 || input_size % 32 != 0)
    fail("input_size " + std::to_string(input_size) + " (a multiple of 32 in [64, 2048])");
  if (prototypes < 1 || prototypes > 256) fail("prototypes " + std::to_string(prototypes));
  if (classes < 1 || classes > 100) fail("classes " + std::to_string(classes));
  if (neck_channels < 8 || neck_channels > 1024) fail("neck_channels " + std::to_string(neck_channels));
  if (!(input_tone >= 0 && input_tone < 255)) fail("input_tone " + std::to_string(input_tone) + " out of [0, 255)");
}

// ---------------------------------------------------------------------------------------- layers

namespace {

enum class Act { kNone, kRelu, kRelu6 };

class ConvBnImpl : public nn::Module {
 public:
  ConvBnImpl(int64_t in, int64_t out, int64_t k, int64_t stride, int64_t groups, Act act)
      : conv_(register_module("conv", nn::Conv2d(nn::Conv2dOptions(in, out, k)
                                                      .stride(stride)
                                                      .padding(k / 2)
                                                      .groups(groups)
                                                      .bias(false)))),
        bn_(register_module("bn", nn::BatchNorm2d(out))),
        act_(act) {}
  Tensor forward(Tensor x) {
    x = fused_bias_.defined() ? torch::nn::functional::conv2d(x, conv_->weight,
                                                              torch::nn::functional::Conv2dFuncOptions()
                                                                  .bias(fused_bias_)
                                                                  .stride(conv_->options.stride())
                                                                  .padding(conv_->options.padding())
                                                                  .groups(conv_->options.groups()))
                              : bn_(conv_(x));
    if (act_ == Act::kRelu) return torch::relu(x);
    if (act_ == Act::kRelu6) return torch::clamp(x, 0.0, 6.0);
    return x;
  }
  // Folds the batch norm (its running statistics) into the convolution, for inference.
  void Fuse() {
    torch::NoGradGuard guard;
    const Tensor scale = bn_->weight / torch::sqrt(bn_->running_var + bn_->options.eps());
    conv_->weight.set_data((conv_->weight * scale.view({-1, 1, 1, 1})).contiguous(conv_->weight.suggest_memory_format()));
    fused_bias_ = bn_->bias - bn_->running_mean * scale;
  }

 private:
  nn::Conv2d conv_;
  nn::BatchNorm2d bn_;
  Act act_;
  Tensor fused_bias_;
};
TORCH_MODULE(ConvBn);

int64_t Divisible(double v, int64_t d = 8) {
  int64_t r = std::max<int64_t>(d, static_cast<int64_t>(v + d / 2.0) / d * d);
  if (r < 0.9 * v) r += d;
  return r;
}

// MobileNetV2's inverted residual: 1x1 expand, 3x3 depthwise, 1x1 project (linear).
class InvertedResidualImpl : public nn::Module {
 public:
  InvertedResidualImpl(int64_t in, int64_t out, int64_t stride, int64_t expand)
      : residual_(stride == 1 && in == out) {
    const int64_t hidden = in * expand;
    if (expand != 1) body_->push_back(ConvBn(in, hidden, 1, 1, 1, Act::kRelu6));
    body_->push_back(ConvBn(hidden, hidden, 3, stride, hidden, Act::kRelu6));
    body_->push_back(ConvBn(hidden, out, 1, 1, 1, Act::kNone));
    register_module("body", body_);
  }
  Tensor forward(Tensor x) { return residual_ ? x + body_->forward(x) : body_->forward(x); }

 private:
  bool residual_;
  nn::Sequential body_;
};
TORCH_MODULE(InvertedResidual);

// A backbone as three consecutive parts whose outputs are C3, C4, C5.
class StagedBackbone : public BackboneImpl {
 public:
  std::vector<Tensor> forward(Tensor x) override {
    std::vector<Tensor> c;
    for (auto& p : parts_) c.push_back(x = p->forward(x));
    return c;
  }

 protected:
  // Ends a part: `stage` (whose output has `out` channels) becomes the next of C3, C4, C5.
  void EndPart(nn::Sequential& stage, int64_t out) {
    parts_.push_back(register_module("part" + std::to_string(parts_.size()), stage));
    channels.push_back(out);
    stage = nn::Sequential();
  }

 private:
  std::vector<nn::Sequential> parts_;
};

class MobileNetV2Impl : public StagedBackbone {
 public:
  explicit MobileNetV2Impl(double w) {
    // expansion, channels, repeats, stride; C3 after stage 2, C4 after stage 4, C5 after 6.
    const int spec[7][4] = {{1, 16, 1, 1}, {6, 24, 2, 2},  {6, 32, 3, 2}, {6, 64, 4, 2},
                            {6, 96, 3, 1}, {6, 160, 3, 2}, {6, 320, 1, 1}};
    int64_t in = Divisible(32 * w);
    nn::Sequential stage;
    stage->push_back(ConvBn(3, in, 3, 2, 1, Act::kRelu6));
    for (int s = 0; s < 7; ++s) {
      const int64_t out = Divisible(spec[s][1] * w);
      for (int r = 0; r < spec[s][2]; ++r) {
        stage->push_back(InvertedResidual(in, out, r == 0 ? spec[s][3] : 1, spec[s][0]));
        in = out;
      }
      if (s == 2 || s == 4 || s == 6) EndPart(stage, out);
    }
  }
};

// ResNet's bottleneck: 1x1 reduce, 3x3 (strided), 1x1 expand, projection shortcut where needed.
class BottleneckImpl : public nn::Module {
 public:
  BottleneckImpl(int64_t in, int64_t mid, int64_t out, int64_t stride) {
    body_->push_back(ConvBn(in, mid, 1, 1, 1, Act::kRelu));
    body_->push_back(ConvBn(mid, mid, 3, stride, 1, Act::kRelu));
    body_->push_back(ConvBn(mid, out, 1, 1, 1, Act::kNone));
    register_module("body", body_);
    if (stride != 1 || in != out) {
      shortcut_ = register_module("shortcut", ConvBn(in, out, 1, stride, 1, Act::kNone));
    }
  }
  Tensor forward(Tensor x) {
    Tensor y = body_->forward(x);
    return torch::relu(y + (shortcut_ ? shortcut_->forward(x) : x));
  }

 private:
  nn::Sequential body_;
  ConvBn shortcut_{nullptr};
};
TORCH_MODULE(Bottleneck);

class ResNet50Impl : public StagedBackbone {
 public:
  explicit ResNet50Impl(double w) {
    const int64_t stem = Divisible(64 * w);
    nn::Sequential first;
    first->push_back(ConvBn(3, stem, 7, 2, 1, Act::kRelu));
    first->push_back(nn::MaxPool2d(nn::MaxPool2dOptions(3).stride(2).padding(1)));
    const int repeats[4] = {3, 4, 6, 3};
    int64_t in = stem;
    nn::Sequential stage = first;
    for (int s = 0; s < 4; ++s) {
      const int64_t mid = Divisible(64 * w * (1 << s)), out = mid * 4;
      for (int r = 0; r < repeats[s]; ++r) {
        stage->push_back(Bottleneck(in, mid, out, r == 0 && s > 0 ? 2 : 1));
        in = out;
      }
      if (s >= 1) EndPart(stage, out);
    }
  }
};

nn::Sequential Seq(ConvBn a) {
  nn::Sequential s;
  s->push_back(a);
  return s;
}

constexpr int kStrides[3] = {8, 16, 32};
constexpr double kAnchorSizes[3][kAnchorsPerCell] = {{12, 18, 26}, {36, 50, 70}, {96, 136, 192}};

Tensor Upsample(const Tensor& x, const Tensor& like) {
  return torch::nn::functional::interpolate(
      x, torch::nn::functional::InterpolateFuncOptions()
             .size(std::vector<int64_t>{like.size(2), like.size(3)})
             .mode(torch::kNearest));
}

}  // namespace

// ---------------------------------------------------------------------------------------- network

void RpnNetImpl::set_input_tone(double tone) {
  RpnConfig c = config_;
  c.input_tone = tone;
  c.Validate();
  config_ = c;
}

RpnNetImpl::RpnNetImpl(const RpnConfig& config) : config_(config) {
  config_.Validate();
  if (config_.backbone == "resnet50") {
    backbone_ = std::make_shared<ResNet50Impl>(config_.width);
  } else {
    backbone_ = std::make_shared<MobileNetV2Impl>(config_.width);
  }
  register_module("backbone", backbone_);
  const int64_t f = config_.neck_channels;
  const int64_t per_anchor = 1 + 4 + config_.classes + config_.prototypes;
  for (int l = 0; l < 3; ++l) {
    const std::string n = std::to_string(l);
    lateral_.push_back(register_module("lateral" + n, Seq(ConvBn(backbone_->channels[l], f, 1, 1, 1, Act::kRelu))));
    smooth_.push_back(register_module("smooth" + n, Seq(ConvBn(f, f, 3, 1, 1, Act::kRelu))));
    if (l < 2) down_.push_back(register_module("down" + n, Seq(ConvBn(f, f, 3, 2, 1, Act::kRelu))));
    heads_.push_back(register_module("head" + n, Seq(ConvBn(f, f, 3, 1, 1, Act::kRelu))));
    auto out = register_module(
        "head_out" + n, nn::Conv2d(nn::Conv2dOptions(f, kAnchorsPerCell * per_anchor, 3).padding(1)));
    // A confidence prior of 1 %: the first steps are not swamped by the many easy negatives.
    torch::NoGradGuard no_grad;
    auto bias = out->bias.view({kAnchorsPerCell, per_anchor});
    bias.zero_();
    bias.select(1, 0).fill_(-std::log(99.0));
    head_out_.push_back(out);
  }
  const int64_t proto_in = config_.proto_source == "c3" ? backbone_->channels[0] : f;
  // Three 3x3 convolutions at stride 8, then x2 upsampling and a 1x1 to the k prototypes at
  // stride 4 (a 3x3 at stride 4 would cost as much as the whole backbone).
  proto_trunk_ = nn::Sequential(ConvBn(proto_in, f, 3, 1, 1, Act::kRelu), ConvBn(f, f, 3, 1, 1, Act::kRelu),
                                ConvBn(f, f, 3, 1, 1, Act::kRelu));
  proto_tail_ = nn::Sequential(nn::Conv2d(nn::Conv2dOptions(f, config_.prototypes, 1)));
  register_module("proto_trunk", proto_trunk_);
  register_module("proto_tail", proto_tail_);
  anchors_ = register_buffer("anchors", MakeAnchors(config_.input_size));
}

RpnOutput RpnNetImpl::forward(Tensor images) {
  const std::vector<Tensor> c = backbone_->forward(images);
  // PANet: top-down, then bottom-up.
  Tensor p[3];
  for (int l = 0; l < 3; ++l) p[l] = lateral_[l]->forward(c[l]);
  p[1] = p[1] + Upsample(p[2], p[1]);
  p[0] = p[0] + Upsample(p[1], p[0]);
  for (int l = 0; l < 3; ++l) p[l] = smooth_[l]->forward(p[l]);
  Tensor n[3];
  n[0] = p[0];
  n[1] = p[1] + down_[0]->forward(n[0]);
  n[2] = p[2] + down_[1]->forward(n[1]);

  const int64_t b = images.size(0), k = config_.prototypes, cls = config_.classes;
  const int64_t per_anchor = 1 + 4 + cls + k;
  std::vector<Tensor> flat;
  for (int l = 0; l < 3; ++l) {
    Tensor h = head_out_[l]->forward(heads_[l]->forward(n[l]));
    flat.push_back(h.permute({0, 2, 3, 1}).reshape({b, -1, per_anchor}));
  }
  Tensor all = torch::cat(flat, 1);
  RpnOutput out;
  out.conf = all.select(2, 0);
  out.boxes = all.narrow(2, 1, 4);
  out.classes = all.narrow(2, 5, cls);
  out.coeffs = torch::tanh(all.narrow(2, 5 + cls, k));
  Tensor src = config_.proto_source == "c3" ? c[0] : n[0];
  Tensor t = proto_trunk_->forward(src);
  t = torch::nn::functional::interpolate(
      t, torch::nn::functional::InterpolateFuncOptions()
             .scale_factor(std::vector<double>{2.0, 2.0})
             .mode(torch::kBilinear)
             .align_corners(false));
  out.protos = torch::relu(proto_tail_->forward(t)).permute({0, 2, 3, 1});
  return out;
}

Tensor MakeAnchors(int size) {
  std::vector<float> a;
  const double scale = size / 416.0;
  for (int l = 0; l < 3; ++l) {
    const int cells = size / kStrides[l];
    for (int y = 0; y < cells; ++y) {
      for (int x = 0; x < cells; ++x) {
        for (int s = 0; s < kAnchorsPerCell; ++s) {
          const double d = kAnchorSizes[l][s] * scale;
          a.insert(a.end(), {static_cast<float>((x + 0.5) * kStrides[l]),
                             static_cast<float>((y + 0.5) * kStrides[l]), static_cast<float>(d),
                             static_cast<float>(d)});
        }
      }
    }
  }
  return torch::tensor(a).view({-1, 4});
}

double InputToneGamma(double mean, double tone) {
  if (tone <= 0 || mean >= tone) return 1.0;
  if (mean < 1.0) return kMinInputGamma;
  return std::max(kMinInputGamma, std::log(tone / 255.0) / std::log(mean / 255.0));
}

Tensor Normalise(const Tensor& rgb, double tone) {
  static constexpr float kMean[3] = {0.485f, 0.456f, 0.406f}, kSpread[3] = {0.229f, 0.224f, 0.225f};
  if (tone <= 0 && rgb.is_contiguous() && rgb.dim() == 3 && rgb.size(2) == 3) {
    // One pass, into the pixels' own order: the [3, H, W] result is laid out channels-last, as
    // the network runs, and each value is the same float operations as the general path's.
    const int64_t h = rgb.size(0), w = rgb.size(1);
    Tensor x = torch::empty({h, w, 3}, torch::kFloat);
    const std::uint8_t* in = rgb.data_ptr<std::uint8_t>();
    float* out = x.data_ptr<float>();
    for (int64_t i = 0; i < h * w * 3; i += 3) {
      for (int c = 0; c < 3; ++c) out[i + c] = (static_cast<float>(in[i + c]) / 255.0f - kMean[c]) / kSpread[c];
    }
    return x.permute({2, 0, 1});
  }
  static const Tensor mean = torch::from_blob(const_cast<float*>(kMean), {3, 1, 1}, torch::kFloat).clone();
  static const Tensor spread = torch::from_blob(const_cast<float*>(kSpread), {3, 1, 1}, torch::kFloat).clone();
  Tensor x = rgb.permute({2, 0, 1}).to(torch::kFloat) / 255.0;
  if (tone > 0) {
    // Rec. 601 luma of the 8-bit values, as the dataset's luminance figures are.
    const double luma = 255.0 * (0.299 * x[0].mean().item<double>() + 0.587 * x[1].mean().item<double>() +
                                 0.114 * x[2].mean().item<double>());
    const double gamma = InputToneGamma(luma, tone);
    if (gamma < 1.0) x = x.pow(gamma);
  }
  return (x - mean) / spread;
}

// ---------------------------------------------------------------------------------------- boxes

Tensor BoxIou(const Tensor& a, const Tensor& b) {
  auto area = [](const Tensor& t) {
    return (t.select(1, 2) - t.select(1, 0)).clamp_min(0) * (t.select(1, 3) - t.select(1, 1)).clamp_min(0);
  };
  const Tensor lt = torch::max(a.unsqueeze(1).narrow(2, 0, 2), b.unsqueeze(0).narrow(2, 0, 2));
  const Tensor rb = torch::min(a.unsqueeze(1).narrow(2, 2, 2), b.unsqueeze(0).narrow(2, 2, 2));
  const Tensor wh = (rb - lt).clamp_min(0);
  const Tensor inter = wh.select(2, 0) * wh.select(2, 1);
  return inter / (area(a).unsqueeze(1) + area(b).unsqueeze(0) - inter).clamp_min(1e-9);
}

namespace {
Tensor AnchorXyxy(const Tensor& anchors) {
  const Tensor c = anchors.narrow(1, 0, 2), s = anchors.narrow(1, 2, 2);
  return torch::cat({c - s / 2, c + s / 2}, 1);
}
}  // namespace

Tensor EncodeBoxes(const Tensor& boxes, const Tensor& anchors) {
  const Tensor c = (boxes.narrow(1, 0, 2) + boxes.narrow(1, 2, 2)) / 2;
  const Tensor s = (boxes.narrow(1, 2, 2) - boxes.narrow(1, 0, 2)).clamp_min(1.0);
  return torch::cat({(c - anchors.narrow(1, 0, 2)) / anchors.narrow(1, 2, 2) / 0.1,
                     torch::log(s / anchors.narrow(1, 2, 2)) / 0.2},
                    1);
}

Tensor DecodeBoxes(const Tensor& offsets, const Tensor& anchors) {
  const Tensor c = anchors.narrow(1, 0, 2) + offsets.narrow(1, 0, 2) * 0.1 * anchors.narrow(1, 2, 2);
  const Tensor s = anchors.narrow(1, 2, 2) * torch::exp(offsets.narrow(1, 2, 2).clamp_max(6.0) * 0.2);
  return torch::cat({c - s / 2, c + s / 2}, 1);
}

Tensor FastNms(const Tensor& boxes, const Tensor& scores, double iou_threshold) {
  if (boxes.size(0) == 0) return torch::empty({0}, torch::kLong);
  const Tensor order = std::get<1>(scores.sort(0, /*descending=*/true));
  const Tensor sorted = boxes.index_select(0, order);
  const Tensor iou = BoxIou(sorted, sorted).triu(1);
  const Tensor worst = std::get<0>(iou.max(0));
  return order.masked_select(worst <= iou_threshold);
}

Tensor CropMasks(const Tensor& masks, const Tensor& boxes) {
  const int64_t h = masks.size(1), w = masks.size(2);
  const Tensor xs = torch::arange(w, masks.options()).view({1, 1, w}) + 0.5;
  const Tensor ys = torch::arange(h, masks.options()).view({1, h, 1}) + 0.5;
  auto col = [&](int i) { return boxes.select(1, i).view({-1, 1, 1}); };
  const Tensor inside = (xs >= col(0)) & (xs < col(2)) & (ys >= col(1)) & (ys < col(3));
  return masks * inside.to(masks.dtype());
}

Tensor MaskLogits(const Tensor& protos, const Tensor& coeffs) {
  const int64_t h = protos.size(0), w = protos.size(1);
  return torch::matmul(protos.reshape({h * w, -1}), coeffs.t()).t().reshape({-1, h, w});  // [P, h, w]
}

Tensor AssembleMasks(const Tensor& protos, const Tensor& coeffs, const Tensor& boxes_proto) {
  return CropMasks(torch::sigmoid(MaskLogits(protos, coeffs)), boxes_proto);
}

// ---------------------------------------------------------------------------------------- losses

RpnLosses ComputeLosses(const RpnOutput& out, const Tensor& anchors, const std::vector<RpnTarget>& targets,
                        const LossWeights& weights) {
  const int64_t b = out.conf.size(0), n = out.conf.size(1);
  const Tensor anchors_xyxy = AnchorXyxy(anchors);
  constexpr double stride = 4.0;  // prototypes are at a quarter of the input
  Tensor conf_target = torch::zeros({b, n});
  Tensor conf_weight = torch::zeros({b, n});
  std::vector<Tensor> box_terms, cls_terms, mask_terms;
  int64_t positives = 0;
  // A negative's confidence loss, BCE against 0, is softplus of its logit: ranking the logits
  // ranks the losses.
  const Tensor conf_logits = out.conf.detach();
  for (int64_t i = 0; i < b; ++i) {
    const RpnTarget& t = targets[static_cast<size_t>(i)];
    const int64_t g = t.boxes.size(0);
    Tensor pos = torch::zeros({n}, torch::kBool), neg = torch::ones({n}, torch::kBool);
    Tensor matched = torch::zeros({n}, torch::kLong);
    if (g > 0) {
      const Tensor iou = BoxIou(anchors_xyxy, t.boxes);  // [n, g]
      auto [best_iou, best_gt] = iou.max(1);
      const Tensor best_anchor = std::get<1>(iou.max(0));  // [g]
      best_iou.index_put_({best_anchor}, torch::full({g}, 2.0f));
      best_gt.index_put_({best_anchor}, torch::arange(g));
      pos = best_iou >= 0.5;
      neg = best_iou < 0.4;
      matched = best_gt;
    }
    const Tensor pos_idx = pos.nonzero().view(-1);
    const int64_t np = pos_idx.size(0);
    positives += np;
    // Hard negatives: the 3 * max(np, 1) negatives with the highest confidence loss.
    Tensor neg_loss = conf_logits[i].masked_fill(~neg, -std::numeric_limits<float>::infinity());
    const int64_t keep = std::min<int64_t>(3 * std::max<int64_t>(np, 1), neg.sum().item<int64_t>());
    const Tensor hard = std::get<1>(neg_loss.topk(keep));
    conf_target[i].index_put_({pos_idx}, 1.0);
    conf_weight[i].index_put_({pos_idx}, 1.0);
    conf_weight[i].index_put_({hard}, 1.0);
    if (np == 0) continue;
    const Tensor gt_of_pos = matched.index_select(0, pos_idx);
    const Tensor anchors_pos = anchors.index_select(0, pos_idx);
    const Tensor gt_boxes = t.boxes.index_select(0, gt_of_pos);
    box_terms.push_back(torch::smooth_l1_loss(out.boxes[i].index_select(0, pos_idx),
                                              EncodeBoxes(gt_boxes, anchors_pos), at::Reduction::Sum));
    const Tensor cls_target =
        torch::one_hot(t.labels.index_select(0, gt_of_pos), out.classes.size(2)).to(torch::kFloat);
    cls_terms.push_back(torch::binary_cross_entropy_with_logits(out.classes[i].index_select(0, pos_idx),
                                                                cls_target, {}, {}, at::Reduction::Sum));
    // Masks: at most 100 positives, evenly spread over the list.
    Tensor sel = torch::arange(np);
    if (np > 100) sel = torch::linspace(0, np - 1, 100).to(torch::kLong);
    const Tensor mp = pos_idx.index_select(0, sel), mg = gt_of_pos.index_select(0, sel);
    const Tensor boxes_proto = t.boxes.index_select(0, mg) / stride;
    const Tensor pred = AssembleMasks(out.protos[i], out.coeffs[i].index_select(0, mp), boxes_proto);
    const Tensor truth = CropMasks(t.masks.index_select(0, mg), boxes_proto);
    const Tensor area = ((boxes_proto.select(1, 2) - boxes_proto.select(1, 0)) *
                         (boxes_proto.select(1, 3) - boxes_proto.select(1, 1)))
                            .clamp_min(1.0);
    mask_terms.push_back(((pred - truth).pow(2).sum({1, 2}) / area).sum() * (static_cast<double>(np) / mp.size(0)));
  }
  const double norm = std::max<int64_t>(positives, 1);
  RpnLosses l;
  l.conf = (torch::binary_cross_entropy_with_logits(out.conf, conf_target, {}, {}, at::Reduction::None) *
            conf_weight)
               .sum() /
           norm;
  auto sum = [&](const std::vector<Tensor>& v) {
    return v.empty() ? torch::zeros({}) : torch::stack(v).sum() / norm;
  };
  l.box = sum(box_terms);
  l.cls = sum(cls_terms);
  l.mask = sum(mask_terms);
  l.total = weights.conf * l.conf + weights.box * l.box + weights.cls * l.cls + weights.mask * l.mask;
  return l;
}

// ---------------------------------------------------------------------------------------- decode

std::vector<RpnDetection> Decode(const RpnOutput& out, int64_t image, const Tensor& anchors,
                                 double score_threshold, double nms_iou, int top_k) {
  torch::NoGradGuard guard;
  const Tensor scores = torch::sigmoid(out.conf[image]);
  Tensor idx = (scores > score_threshold).nonzero().view(-1);
  if (idx.size(0) == 0) return {};
  if (idx.size(0) > top_k) {
    idx = idx.index_select(0, std::get<1>(scores.index_select(0, idx).topk(top_k)));
  }
  const Tensor boxes = DecodeBoxes(out.boxes[image].index_select(0, idx), anchors.index_select(0, idx));
  const Tensor s = scores.index_select(0, idx);
  const Tensor keep = FastNms(boxes, s, nms_iou);
  const Tensor kb = boxes.index_select(0, keep), ks = s.index_select(0, keep);
  const Tensor kept_idx = idx.index_select(0, keep);
  const Tensor labels = out.classes[image].index_select(0, kept_idx).argmax(1);
  const Tensor masks = MaskLogits(out.protos[image], out.coeffs[image].index_select(0, kept_idx));
  std::vector<RpnDetection> dets;
  const auto b = kb.accessor<float, 2>();
  for (int64_t j = 0; j < kb.size(0); ++j) {
    dets.push_back({b[j][0], b[j][1], b[j][2], b[j][3], ks[j].item<float>(),
                    static_cast<int>(labels[j].item<int64_t>()), masks[j]});
  }
  return dets;
}

// ---------------------------------------------------------------------------------------- files

void FuseForInference(RpnNet& net) {
  net->eval();
  for (const auto& m : net->modules(/*include_self=*/false)) {
    if (auto* c = dynamic_cast<ConvBnImpl*>(m.get())) c->Fuse();
  }
}

void ToChannelsLast(torch::nn::Module& m) {
  torch::NoGradGuard guard;
  for (auto& p : m.parameters())
    if (p.dim() == 4) p.set_data(p.contiguous(torch::MemoryFormat::ChannelsLast));
}

void SaveRpn(RpnNet& net, const std::string& path) { SaveModelFile(*net, net->config().ToJson(), path); }

RpnNet LoadRpn(const std::string& path) { return LoadModelFile<RpnNet, RpnConfig>(path, "RPN"); }

}  // namespace pomona::a3n
