#pragma once

// Labelled synthetic RGB-D datasets. Frame i is a pure function of (scenario, seed, i): its
// orchard (a new seeded section every `frames_per_scene` frames), camera kind (even frames: the
// base camera's intrinsics at 0.6 - 1.2 m from the canopy; odd: the wrist camera's at 0.3 - 0.6 m
// from a fruit), pose, lighting and noise. So a resumed run writes exactly what an uninterrupted
// one would.
//
// Layout of DIR:
//   rgb/NNNNNN.png, depth/NNNNNN.png (16-bit mm, 0 = none), masks/NNNNNN.png (16-bit instance ids)
//   labels/NNNNNN.json     per frame: camera, split, condition, fruit labels with COCO RLE masks; written
//                          last, so a frame counts as done once it exists
//   annotations.json       COCO instance segmentation ("apple"), images carry their camera
//   grasps.json            per annotation: centre, approach, Euler angles, distance, visible fraction
//   dataset.json           manifest: scenario, seed, frames, split, frames_per_scene

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "common/scenario.h"
#include "sim/orchard.h"

namespace pomona {

struct DatasetOptions {
  int frames = 100;
  std::string out;
  std::vector<std::pair<std::string, double>> split{{"train", 0.8}, {"val", 0.2}};
  bool resume = false;
  bool randomise = true;     // domain randomisation of lighting and colour per frame
  // The light and camera of each frame: "nominal" (the scenario's render section as it is), one
  // of the field conditions (render.preset values other than nominal: each frame under it, with
  // the field scene and the colour sensor on), "field", a mix of all of them (FieldMix), or
  // "each", all of them in turn (two frames each: a base and a wrist view).
  std::string conditions = "nominal";
  int frames_per_scene = 8;
  int min_visible_pixels = 20;  // smaller fragments get no annotation
};

struct DatasetResult {
  int frames_written = 0;   // this run
  int frames_skipped = 0;   // already present (resume)
  int annotations = 0;
  double seconds = 0.0;
};

// The field mix: each condition's share of a "field" dataset's frames.
const std::vector<std::pair<std::string, double>>& FieldMix();
// The condition names --conditions takes: nominal, the field conditions, field, each.
std::vector<std::string> DatasetConditions();

// Parses "train:0.8,val:0.2"; throws std::invalid_argument (fractions must be positive and sum
// to 1 within 1e-6).
std::vector<std::pair<std::string, double>> ParseSplit(const std::string& text);

// The orchard section of a dataset's scene (frame i shows scene i / frames_per_scene) for the
// scenario and seed of its manifest: what benches that need the true geometry behind a frame
// regenerate. `conditions` is the dataset's (DatasetOptions::conditions, the manifest's): in a
// "field" mix the canopy is drawn per scene, 1 to 2.5 times the scenario's leaves, in rosettes
// of 4 - 8 in three scenes of five (the wood and the fruit are the scenario's).
Orchard DatasetOrchard(const Scenario& scenario, int scene, const std::string& conditions = "nominal");

// Writes the dataset; `progress(done, total)` is called after each frame. Throws
// std::invalid_argument when DIR holds another dataset (or any frames, without resume).
DatasetResult WriteDataset(const Scenario& scenario, const DatasetOptions& options,
                           const std::function<void(int, int)>& progress = {});

// WriteDataset's three steps, for worker processes (pomona dataset --jobs): DIR checked and its
// manifest written; the frames of the scenes s with s % parts == part (progress counts this
// part's frames); the COCO file and the grasp table from every frame's labels (returns the
// annotations; std::invalid_argument naming a frame that is missing or unreadable).
void PrepareDataset(const Scenario& scenario, const DatasetOptions& options);
DatasetResult WriteDatasetFrames(const Scenario& scenario, const DatasetOptions& options, int part, int parts,
                                 const std::function<void(int, int)>& progress = {});
int AssembleDataset(const Scenario& scenario, const DatasetOptions& options);
// How many frames of DIR are done (their labels written).
int DatasetFramesDone(const DatasetOptions& options);

}  // namespace pomona
