#pragma once

// A3N's region proposal network: YOLACT-style single-shot instance segmentation.
//
//   image -> backbone (MobileNetV2-style or ResNet-50-style) -> C3, C4, C5 (strides 8, 16, 32)
//         -> PANet (top-down, then bottom-up fusion) -> N3, N4, N5
//         -> one head per level: per anchor 1 + 4 + c + k outputs (confidence logit, box offsets,
//            class logits, mask coefficients in [-1, 1])
//   N3 (or C3, `proto_source`) -> prototype branch -> k prototypes at stride 4
//   mask of a detection = sigmoid(prototypes x coefficients), cropped by its box.
//
// Boxes are (x1, y1, x2, y2) in input pixels; anchors are square, three sizes per level; box
// offsets are encoded as SSD does (centre offsets / 0.1 of the anchor size, log size ratios / 0.2).
// Only this header and the few files that train or run the network include torch.

#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

namespace pomona::a3n {

struct RpnConfig {
  std::string backbone = "mobilenet_v2";  // mobilenet_v2 | resnet50
  double width = 1.0;                     // backbone channel multiplier
  int input_size = 416;                   // square input, px (a multiple of 32)
  int prototypes = 32;                    // k
  std::string proto_source = "panet";     // panet (N3) | c3 (the backbone's C3), the paper's ablation
  int classes = 1;                        // c
  int neck_channels = 64;                 // PANet, heads and prototype branch width
  // Input tone: a frame whose mean 8-bit luminance is below this is lifted by the gamma curve that
  // takes its mean there, before the net sees it (0 = off). Auto-exposure leaves dusk and shaded
  // frames with most of the canopy in the lowest tenth of the range, where the features trained
  // on daylight frames do not fire; the curve brings them into the range without touching
  // daylight frames. It is part of the model: training and inference both apply it.
  double input_tone = 0.0;

  std::string ToJson() const;
  static RpnConfig FromJson(const std::string& text);  // throws std::invalid_argument
  void Validate() const;                               // throws std::invalid_argument
};

// What the network computes for a batch of B images.
struct RpnOutput {
  torch::Tensor conf;    // [B, N] logits
  torch::Tensor boxes;   // [B, N, 4] encoded offsets
  torch::Tensor classes; // [B, N, c] logits
  torch::Tensor coeffs;  // [B, N, k] in [-1, 1]
  torch::Tensor protos;  // [B, H/4, W/4, k] >= 0
};

class BackboneImpl : public torch::nn::Module {
 public:
  virtual std::vector<torch::Tensor> forward(torch::Tensor x) = 0;  // C3, C4, C5
  std::vector<int64_t> channels;                                    // of C3, C4, C5
};

class RpnNetImpl : public torch::nn::Module {
 public:
  explicit RpnNetImpl(const RpnConfig& config);
  RpnOutput forward(torch::Tensor images);  // [B, 3, S, S], normalised (see Normalise)

  const RpnConfig& config() const { return config_; }
  void set_input_tone(double tone);  // preprocessing only: the weights are unchanged
  const torch::Tensor& anchors() const { return anchors_; }  // [N, 4] cx, cy, w, h in px

 private:
  RpnConfig config_;
  std::shared_ptr<BackboneImpl> backbone_;
  std::vector<torch::nn::Sequential> lateral_, smooth_, down_, heads_;
  std::vector<torch::nn::Conv2d> head_out_;
  torch::nn::Sequential proto_trunk_{nullptr}, proto_tail_{nullptr};
  torch::Tensor anchors_;
};
TORCH_MODULE(RpnNet);

// Anchors of every level for a square input of `size` px, in the order the heads emit them
// (level, row, column, size): [N, 4] as cx, cy, w, h.
torch::Tensor MakeAnchors(int size);
constexpr int kAnchorsPerCell = 3;

// uint8 HWC RGB rows -> the network's input [3, H, W] float (ImageNet mean and spread), after
// the input tone curve of `tone` (RpnConfig::input_tone; 0 = none).
torch::Tensor Normalise(const torch::Tensor& rgb_hwc_uint8, double tone = 0.0);

// The gamma (<= 1) that Normalise applies to an image of mean 8-bit luminance `mean` for a tone
// target `tone`: 1 where the image is at or above the target or the tone is off; at least
// kMinInputGamma.
double InputToneGamma(double mean, double tone);
constexpr double kMinInputGamma = 0.4;

// Boxes (x1, y1, x2, y2) [N, 4] x [M, 4] -> IoU [N, M].
torch::Tensor BoxIou(const torch::Tensor& a, const torch::Tensor& b);
torch::Tensor EncodeBoxes(const torch::Tensor& boxes_xyxy, const torch::Tensor& anchors);
torch::Tensor DecodeBoxes(const torch::Tensor& offsets, const torch::Tensor& anchors);

// Fast NMS: of the detections sorted by score, drop each whose IoU with any higher-scoring one
// exceeds `iou_threshold` (computed from one upper-triangular IoU matrix, so a dropped box can
// still suppress). Returns the kept indices into `boxes`, best first.
torch::Tensor FastNms(const torch::Tensor& boxes, const torch::Tensor& scores, double iou_threshold);

// protos x coeffs for P detections: protos [h, w, k], coeffs [P, k] -> [P, h, w] mask logits.
torch::Tensor MaskLogits(const torch::Tensor& protos, const torch::Tensor& coeffs);
// sigmoid(MaskLogits) each zeroed outside its box (boxes [P, 4] in prototype pixels): the
// masks the loss compares.
torch::Tensor AssembleMasks(const torch::Tensor& protos, const torch::Tensor& coeffs,
                            const torch::Tensor& boxes_proto);
// Zero outside each box: masks [P, h, w], boxes [P, 4] x1, y1, x2, y2 in mask pixels.
torch::Tensor CropMasks(const torch::Tensor& masks, const torch::Tensor& boxes);

// Ground truth of one training image.
struct RpnTarget {
  torch::Tensor boxes;   // [G, 4] x1, y1, x2, y2 in input px
  torch::Tensor labels;  // [G] int64 class index in [0, c)
  torch::Tensor masks;   // [G, h, w] float in [0, 1] at prototype resolution
};

struct RpnLosses {
  torch::Tensor total, conf, box, cls, mask;
};

struct LossWeights {
  double conf = 1.0, box = 1.0, cls = 1.0, mask = 2.5;
};

// Anchors with IoU >= 0.5 to a ground-truth box (and each box's best anchor) are positives, IoU
// < 0.4 negatives. Confidence: binary cross-entropy over the positives and the hardest negatives
// (3 per positive); class: binary cross-entropy on the positives; box: smooth-L1 on the encoded
// offsets of the positives; mask: squared error of the assembled mask against the truth inside
// the true box, per pixel of the box (at most 100 positives per image).
RpnLosses ComputeLosses(const RpnOutput& out, const torch::Tensor& anchors,
                        const std::vector<RpnTarget>& targets, const LossWeights& weights = {});

struct RpnDetection {
  float x1, y1, x2, y2;  // input px
  float score;
  int label;
  // [h, w] mask logits at prototype resolution, not cropped: a caller sampling them at a finer
  // resolution crops there (cropping the coarse cells first erodes a small fruit's mask).
  torch::Tensor mask_logits;
};

// Decodes one image of a batch: sigmoid confidence above `score_threshold`, the best `top_k`,
// fast NMS, mask logits.
std::vector<RpnDetection> Decode(const RpnOutput& out, int64_t image, const torch::Tensor& anchors,
                                 double score_threshold = 0.3, double nms_iou = 0.5, int top_k = 200);

// Puts every 4-D parameter and buffer of `m` in channels-last layout (faster convolutions on
// the CPU with oneDNN; feed it channels-last inputs).
void ToChannelsLast(torch::nn::Module& m);

// Folds every batch norm into its convolution (inference only: the net must not be trained or
// saved afterwards). Same outputs within float rounding, fewer passes over the features.
void FuseForInference(RpnNet& net);

// Model files: one torch archive holding the weights and the config (as JSON). Load throws
// std::runtime_error naming the file when it is missing, corrupt or not an RPN model.
void SaveRpn(RpnNet& net, const std::string& path);
RpnNet LoadRpn(const std::string& path);

}  // namespace pomona::a3n
