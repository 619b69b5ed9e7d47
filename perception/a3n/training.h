#pragma once

// The training loop both A3N networks share: Adam, checkpoints, resume, a CSV of the losses and
// a PNG of their curves.
//
// Files, for --out M.pt:
//   M.pt             the model (weights + config), rewritten atomically after every epoch
//   M.ckpt/          model-N.pt, optim-N.pt (N: steps done), then state.json {epoch, step, model,
//                    optim} naming them: written every `checkpoint_every` steps and at the end of
//                    each epoch. state.json is the commit point (a kill before it leaves the
//                    previous checkpoint whole); --resume continues from it exactly (data order
//                    and augmentation are functions of seed, epoch and step)
//   M.losses.csv     epoch, step, split, then one column per loss term: train rows are means over
//                    each checkpoint interval, val rows come at the end of each epoch
//   M.losses.png     the curves

#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/rng.h"

namespace pomona::a3n {

using LossTerms = std::vector<std::pair<std::string, double>>;  // the first is the total

class TrainingTask {
 public:
  virtual ~TrainingTask() = default;
  virtual torch::nn::Module& Model() = 0;
  virtual int64_t StepsPerEpoch() const = 0;
  // Loss of one training batch (the first term is what is minimised) and its logged terms.
  virtual std::pair<torch::Tensor, LossTerms> Step(int epoch, int64_t step) = 0;
  // Mean losses on the validation data, same terms; empty when there is none.
  virtual LossTerms Validate() = 0;
  virtual void SaveModel(const std::string& path) = 0;
};

struct TrainOptions {
  std::string out;        // model path (M.pt)
  int epochs = 30;
  bool resume = false;
  double lr = 1e-3;
  // "constant", or "cosine": from lr down to lr / 100 over the whole run (a function of epoch
  // and step, so a resumed run with the same --epochs follows the same curve).
  std::string lr_schedule = "constant";
  // Over the run's first `warmup_steps` steps the rate rises linearly from a hundredth of the
  // scheduled one to all of it: Adam's first steps, with no history of gradient sizes, move
  // every weight by about the learning rate, which knocks a trained net (--init) off its optimum.
  int64_t warmup_steps = 0;
  int checkpoint_every = 100;  // steps
};

// The learning rate of step `step` of epoch `epoch` (of `epochs`, `steps` per epoch).
double ScheduledLr(const TrainOptions& o, int epoch, int64_t step, int64_t steps);

struct TrainProgress {
  int epoch = 0, epochs = 0;
  int64_t step = 0, steps = 0;  // within the epoch
  LossTerms running;            // means since the last checkpoint
  double lr = 0.0;              // of the last step
};

// The order of an epoch's n items: a permutation of 0 .. n-1 that depends only on (seed, epoch,
// stream), so a resumed run sees the same batches.
std::vector<size_t> EpochOrder(size_t n, std::uint64_t seed, int epoch, std::string_view stream);
// The augmentation stream of one training step, a function of (seed, epoch, step, stream).
Rng StepRng(std::uint64_t seed, int epoch, int64_t step, std::string_view stream);

// Runs (or resumes) training to `epochs`. Throws std::invalid_argument when a checkpoint exists
// and `resume` is false (nothing is overwritten), or `resume` is set and the checkpoint is corrupt.
void RunTraining(TrainingTask& task, const TrainOptions& options,
                 const std::function<void(const TrainProgress&)>& progress = {});

// Draws the loss curves of a losses CSV as a PNG (one panel per term; train and val).
void PlotLosses(const std::string& csv_path, const std::string& png_path);

// Paths derived from the model path.
std::string CheckpointDir(const std::string& model_path);
std::string LossesCsv(const std::string& model_path);

}  // namespace pomona::a3n
