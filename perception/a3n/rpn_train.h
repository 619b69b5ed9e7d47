#pragma once

// Training the region proposal network on a Pomona dataset: batches of augmented frames
// (random crop of 70 - 100 % of each side, horizontal flip, brightness, contrast and colour
// balance jitter), resized to the network's square input; targets are the labelled fruit's
// visible masks and their boxes.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/rng.h"
#include "perception/a3n/dataset.h"
#include "perception/a3n/rpn_net.h"
#include "perception/a3n/training.h"

namespace pomona::a3n {

struct RpnSample {
  torch::Tensor image;  // [3, S, S] normalised
  RpnTarget target;
};

// Frame `index` of `data` as the input of a net of `config` (its size and input tone); `rng`
// null = no augmentation. Fruit whose visible part covers fewer than `min_pixels` input pixels
// are left out.
RpnSample MakeRpnSample(const DatasetReader& data, int index, const RpnConfig& config, Rng* rng,
                        int min_pixels = 6);

struct RpnTrainOptions {
  int batch = 4;
  std::uint64_t seed = 1;
  int val_frames = 48;  // validation losses over the first N val frames
  LossWeights loss_weights;  // the paper's 1.0 / 1.0 / 1.0 / 2.5 by default
};

std::unique_ptr<TrainingTask> MakeRpnTask(RpnNet net, const DatasetReader& train, const DatasetReader* val,
                                          const std::vector<int>& train_frames, const std::vector<int>& val_frames,
                                          const RpnTrainOptions& options);

}  // namespace pomona::a3n
