// pomona train rpn|grasp: trains an A3N network on a dataset written by `pomona dataset`.

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "perception/a3n/a3n_perception.h"
#include "perception/a3n/grasp_train.h"
#include "perception/a3n/rpn_train.h"
#include "tools/commands.h"
#include "tools/progress.h"

namespace pomona {

namespace fs = std::filesystem;

namespace {

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

void AddTrainCommand(CLI::App& app, int& code) {
  struct Options {
    std::string network, data, val, out, init;
    a3n::TrainOptions train;
    a3n::RpnConfig rpn;
    a3n::RpnTrainOptions rpn_train;
    a3n::GraspConfig grasp;
    int threads = 2;
    int max_frames = 0;
    int foliage_points = 0;
    CLI::Option* batch_given = nullptr;
    CLI::Option* tone_given = nullptr;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("train", "Train an A3N network (rpn | grasp) on a Pomona dataset");
  sub->add_option("network", o->network, "which network")->required()->check(CLI::IsMember({"rpn", "grasp"}));
  sub->add_option("--data", o->data, "dataset folder (its 'train' split, or every frame if it has none)")
      ->required();
  sub->add_option("--val", o->val, "validation dataset folder (default: the data's 'val' split)");
  sub->add_option("--out", o->out, "model file to write (M.pt; also M.ckpt/, M.losses.csv, M.losses.png)")
      ->required();
  sub->add_option("--epochs", o->train.epochs, "epochs")->check(CLI::Range(1, 100000))->capture_default_str();
  sub->add_flag("--resume", o->train.resume, "continue from the checkpoint in M.ckpt/");
  sub->add_option("--lr", o->train.lr, "Adam learning rate")->check(CLI::PositiveNumber)->capture_default_str();
  sub->add_option("--lr-schedule", o->train.lr_schedule, "constant, or cosine (down to lr / 100 by the last epoch)")
      ->check(CLI::IsMember({"constant", "cosine"}))
      ->capture_default_str();
  sub->add_option("--warmup", o->train.warmup_steps,
                  "steps over which the lr rises from a hundredth of its value (for runs from --init)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--init", o->init,
                  "start from the weights (and architecture) of this model file instead of random ones "
                  "(ignored when --resume finds a checkpoint)");
  o->batch_given = sub->add_option("--batch", o->rpn_train.batch, "images (rpn, default 4) or fruit (grasp, default 32) per batch")
                       ->check(CLI::Range(2, 1024));
  sub->add_option("--seed", o->rpn_train.seed, "seed of the initial weights, data order and augmentation")
      ->capture_default_str();
  sub->add_option("--checkpoint-every", o->train.checkpoint_every, "steps between checkpoints")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  sub->add_option("--threads", o->threads, "libtorch threads")->check(CLI::Range(1, 256))->capture_default_str();
  sub->add_option("--max-frames", o->max_frames, "use at most N training frames (0 = all)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--backbone", o->rpn.backbone, "rpn: backbone")
      ->check(CLI::IsMember({"mobilenet_v2", "resnet50"}))
      ->capture_default_str();
  sub->add_option("--width", o->rpn.width, "rpn: backbone width multiplier")->capture_default_str();
  sub->add_option("--input-size", o->rpn.input_size, "rpn: square input size, px")->capture_default_str();
  sub->add_option("--prototypes", o->rpn.prototypes, "rpn: mask prototypes k")->capture_default_str();
  sub->add_option("--proto-source", o->rpn.proto_source, "rpn: prototype branch input")
      ->check(CLI::IsMember({"panet", "c3"}))
      ->capture_default_str();
  sub->add_option("--neck-channels", o->rpn.neck_channels, "rpn: PANet / head width")->capture_default_str();
  o->tone_given = sub->add_option("--input-tone", o->rpn.input_tone,
                                  "rpn: lift frames whose mean 8-bit luminance is below this to it by a gamma "
                                  "curve, in training and in the model's use (0 = off; with --init, replaces the "
                                  "model's)")
                      ->check(CLI::Range(0.0, 254.0));
  sub->add_option("--box-weight", o->rpn_train.loss_weights.box,
                  "rpn: weight of the box term (the paper's 1.0; confidence 1.0, class 1.0, mask 2.5)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--points", o->grasp.fruit_points, "grasp: points per set (fruit and surroundings)")
      ->capture_default_str();
  sub->add_option("--foliage-points", o->foliage_points,
                  "grasp: points of a third subnet on the leaves within 0.3 m (0 = the paper's two subnets; with "
                  "--init of a net without one, it is added, answering as that net until trained)")
      ->check(CLI::Range(0, 8192));
  sub->callback([o, &code] {
    a3n::TuneTorchForCpu(o->threads);
    const bool batch_given = o->batch_given->count() > 0;
    a3n::DatasetReader data(o->data);
    std::unique_ptr<a3n::DatasetReader> val_data;
    std::vector<int> train_frames = data.Frames("train"), val_frames;
    if (train_frames.empty()) train_frames = data.Frames();
    if (!o->val.empty()) {
      val_data = std::make_unique<a3n::DatasetReader>(o->val);
      val_frames = val_data->Frames();
    } else {
      val_frames = data.Frames("val");
    }
    if (o->max_frames > 0 && train_frames.size() > static_cast<size_t>(o->max_frames))
      train_frames.resize(static_cast<size_t>(o->max_frames));
    if (train_frames.empty()) throw std::invalid_argument("--data " + o->data + ": no finished frames");
    o->train.out = o->out;
    if (fs::path(o->out).has_parent_path()) fs::create_directories(fs::path(o->out).parent_path());

    // The architecture is fixed by the first run: a resumed one reads it from the checkpoint.
    const fs::path ckpt = a3n::CheckpointDir(o->out);
    const fs::path config_path = ckpt / "config.json";
    const bool rpn = o->network == "rpn";
    if (!o->train.resume && fs::exists(ckpt / "state.json")) {  // before any slow preparation
      throw std::invalid_argument("a checkpoint of an earlier run is in " + ckpt.string() +
                                  ": pass --resume to continue it, or remove it to start over");
    }
    o->grasp.env_points = o->grasp.fruit_points;
    o->grasp.foliage_points = o->foliage_points;
    const bool resuming = o->train.resume && fs::exists(config_path);
    torch::manual_seed(o->rpn_train.seed);  // before any net is made (a foliage subnet added to --init's too)
    std::optional<a3n::RpnNet> init_rpn;
    std::optional<a3n::GraspNet> init_grasp;
    if (!o->init.empty() && !resuming) {  // its architecture replaces the flags'
      try {
        if (rpn) {
          const double tone = o->rpn.input_tone;
          init_rpn = a3n::LoadRpn(o->init);
          if (o->tone_given->count() > 0) (*init_rpn)->set_input_tone(tone);
          o->rpn = (*init_rpn)->config();
        } else {
          init_grasp = a3n::LoadGrasp(o->init);
          if (o->foliage_points > 0 && (*init_grasp)->config().foliage_points == 0) {
            init_grasp = a3n::WithFoliage(*init_grasp, o->foliage_points);
          }
          o->grasp = (*init_grasp)->config();
        }
      } catch (const std::runtime_error& e) {
        throw std::invalid_argument(std::string("--init: ") + e.what());
      }
      std::printf("train %s  starting from the weights in %s\n", o->network.c_str(), o->init.c_str());
    }
    if (resuming) {
      if (rpn) o->rpn = a3n::RpnConfig::FromJson(ReadAll(config_path));
      else o->grasp = a3n::GraspConfig::FromJson(ReadAll(config_path));
    } else {
      rpn ? o->rpn.Validate() : o->grasp.Validate();
      fs::create_directories(ckpt);
      std::ofstream(config_path) << (rpn ? o->rpn.ToJson() : o->grasp.ToJson()) << "\n";
    }
    std::unique_ptr<a3n::TrainingTask> task;
    int64_t params = 0;
    if (rpn) {
      a3n::RpnNet net = init_rpn ? *init_rpn : a3n::RpnNet(o->rpn);
      a3n::ToChannelsLast(*net);
      for (const auto& p : net->parameters()) params += p.numel();
      std::printf("train rpn  %s backbone (width %.2f), input %d, %d prototypes from %s, input tone %g, %.2f M "
                  "parameters\n",
                  o->rpn.backbone.c_str(), o->rpn.width, o->rpn.input_size, o->rpn.prototypes,
                  o->rpn.proto_source.c_str(), o->rpn.input_tone, params / 1e6);
      const a3n::DatasetReader* val = val_data ? val_data.get() : (val_frames.empty() ? nullptr : &data);
      task = a3n::MakeRpnTask(net, data, val, train_frames, val_frames, o->rpn_train);
    } else {
      a3n::GraspNet net = init_grasp ? *init_grasp : a3n::GraspNet(o->grasp);
      for (const auto& p : net->parameters()) params += p.numel();
      std::printf("train grasp  %s PointNets of %d points each, %.2f M parameters\n",
                  o->grasp.foliage_points > 0 ? "three (fruit, surroundings, foliage)" : "two", o->grasp.fruit_points,
                  params / 1e6);
      auto extract = [&](const a3n::DatasetReader& d, const std::vector<int>& frames, const char* what) {
        ProgressBar bar(what, "frames");
        auto samples = a3n::ExtractGraspSamples(d, frames, 30, [&](int i, int n) { bar.Update(i, n); },
                                                o->grasp.foliage_points > 0);
        bar.Finish();
        return samples;
      };
      a3n::GraspTrainOptions go;
      go.batch = batch_given ? o->rpn_train.batch : 32;
      go.seed = o->rpn_train.seed;
      std::vector<int> vf = val_frames;
      if (vf.size() > 64) vf.resize(64);
      auto train_samples = extract(data, train_frames, "fruit");
      auto val_samples = extract(val_data ? *val_data : data, vf, "val fruit");
      std::printf("             %zu training fruit, %zu validation fruit\n", train_samples.size(), val_samples.size());
      task = a3n::MakeGraspTask(net, std::move(train_samples), std::move(val_samples), go);
    }
    std::printf("           %zu training frames, %zu validation frames, batch %d, %d epochs -> %s\n",
                train_frames.size(), val_frames.size(), rpn || batch_given ? o->rpn_train.batch : 32, o->train.epochs, o->out.c_str());
    std::fflush(stdout);

    ProgressBar bar("train", "steps");
    const bool tty = isatty(STDERR_FILENO);
    a3n::RunTraining(*task, o->train, [&](const a3n::TrainProgress& p) {
      char note[160];
      std::snprintf(note, sizeof note, "epoch %d/%d  loss %.4f  lr %.2g", p.epoch + 1, p.epochs, p.running[0].second,
                    p.lr);
      const int64_t done = p.epoch * p.steps + p.step, total = p.epochs * p.steps;
      if (tty) {
        bar.Update(static_cast<int>(done), static_cast<int>(total), note);
      } else if (p.step % 25 == 0 || p.step == p.steps) {  // a log line now and then
        std::fprintf(stderr, "train  step %lld/%lld  %s\n", static_cast<long long>(done),
                     static_cast<long long>(total), note);
      }
    });
    bar.Finish();
    std::printf("train %s  done: %s (losses in %s)\n", o->network.c_str(), o->out.c_str(), a3n::LossesCsv(o->out).c_str());
    code = 0;
  });
}

}  // namespace pomona
