#include <cstdio>

#include "sim/dataset_writer.h"
#include "tools/commands.h"
#include "tools/progress.h"
#include "tools/scenario_args.h"

namespace pomona {

void AddDatasetCommand(CLI::App& app, int& code) {
  struct Options {
    ScenarioArgs scenario;
    DatasetOptions dataset;
    std::string split = "train:0.8,val:0.2";
    std::string randomise = "on";
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "dataset", "Write a labelled synthetic RGB-D dataset (COCO masks, ground-truth grasps)");
  opts->scenario.AddTo(*sub);
  sub->add_option("--frames", opts->dataset.frames, "number of frames")
      ->required()
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--out", opts->dataset.out, "output folder")->required();
  sub->add_option("--split", opts->split, "named fractions of the frames")
      ->capture_default_str();
  sub->add_flag("--resume", opts->dataset.resume,
                "continue an interrupted run in the same folder (skips finished frames)");
  sub->add_option("--randomise", opts->randomise, "per-frame lighting and colour randomisation")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  sub->add_option("--frames-per-scene", opts->dataset.frames_per_scene,
                  "frames taken of each generated orchard section")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  sub->callback([opts, &code] {
    const Scenario s = opts->scenario.Load();
    opts->dataset.split = ParseSplit(opts->split);
    opts->dataset.randomise = opts->randomise == "on";
    ProgressBar bar("dataset", "frames");
    const DatasetResult r = WriteDataset(s, opts->dataset, [&](int done, int total) {
      bar.Update(done, total);
    });
    bar.Finish();
    std::printf("dataset  %s: %d frames written, %d already there, %d annotations, %.1f s "
                "(%.1f frames/s)\n",
                opts->dataset.out.c_str(), r.frames_written, r.frames_skipped, r.annotations,
                r.seconds, r.seconds > 0 ? r.frames_written / r.seconds : 0.0);
    code = 0;
  });
}

}  // namespace pomona
