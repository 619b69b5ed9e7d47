#include "sim/dataset_writer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/atomic_file.h"
#include "common/rng.h"
#include "sim/backdrop.h"
#include "sim/camera_rig.h"
#include "sim/coco_rle.h"
#include "sim/d435_noise.h"
#include "sim/image_io.h"
#include "sim/labels.h"
#include "sim/orchard_generator.h"
#include "sim/renderer.h"

namespace pomona {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t index) {
  return Rng(seed ^ (index * 0x9e3779b97f4a7c15ULL)).NextU64();
}

std::string FrameName(int i) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", i);
  return buf;
}

json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw std::invalid_argument("cannot read '" + p.string() + "': " + e.what());
  }
  return j;
}

Eigen::Isometry3d SampleView(const Scenario& s, const Orchard& o, bool base, Rng& rng) {
  const double half_depth = 0.5 * s.orchard.canopy_depth_m;
  double x_min = 0.0, x_max = 0.0;
  for (const Tree& t : o.trees) {
    x_min = std::min(x_min, t.base.x());
    x_max = std::max(x_max, t.base.x());
  }
  if (base || o.fruits.empty()) {
    const double d = rng.Uniform(0.6, 1.2);
    // One draw a statement (z first): a call's arguments are evaluated in an unspecified order,
    // and the same seed must give the same frames whichever compiler built Pomona.
    const double z = rng.Uniform(0.8, 2.4);
    const Eigen::Vector3d eye(rng.Uniform(x_min - 0.3, x_max + 0.3), -(half_depth + d), z);
    const double yaw = rng.Uniform(-0.25, 0.25), tilt = rng.Uniform(-0.25, 0.25);
    const Eigen::Vector3d look(std::sin(yaw), std::cos(yaw) * std::cos(tilt), std::sin(tilt));
    return LookAt(eye, eye + look);
  }
  const Fruit& f = o.fruits[rng.UniformInt(0, static_cast<int>(o.fruits.size()) - 1)];
  const double d = rng.Uniform(0.3, 0.6);
  // From the robot's side (-y), within about 40 deg of straight on.
  const double dir_z = rng.Normal(0.0, 0.3);
  const Eigen::Vector3d dir(rng.Normal(0.0, 0.35), -1.0, dir_z);
  const double target_z = rng.Normal(0.0, 0.03);
  const Eigen::Vector3d target = f.centre + Eigen::Vector3d(rng.Normal(0.0, 0.03), 0.0, target_z);
  return LookAt(target + dir.normalized() * d, target);
}

std::string PickSplit(const std::vector<std::pair<std::string, double>>& split, double u) {
  double acc = 0.0;
  for (const auto& [name, fraction] : split) {
    acc += fraction;
    if (u < acc) return name;
  }
  return split.back().first;
}

// Frame i's condition: drawn from its own stream, so that the frames' other draws (view, light,
// noise) are those of a nominal dataset.
std::string FrameCondition(const DatasetOptions& opt, std::uint64_t seed, int i) {
  // "each": the conditions in turn, a base and a wrist frame each (held-out condition tables).
  if (opt.conditions == "each") return FieldMix()[static_cast<size_t>(i / 2) % FieldMix().size()].first;
  if (opt.conditions != "field") return opt.conditions;
  Rng rng(MixSeed(seed, 2000003ULL + i), "dataset.condition");
  return PickSplit(FieldMix(), rng.Uniform());
}

}  // namespace

const std::vector<std::pair<std::string, double>>& FieldMix() {
  // Daylight under a clear sky most of the time, sun in front and behind alike; the nominal
  // frames keep what the networks already see in the harvest loop.
  static const std::vector<std::pair<std::string, double>> mix{
      {"nominal", 0.15}, {"front_lit", 0.2}, {"backlit", 0.2}, {"overcast", 0.2}, {"low_sun", 0.15}, {"dusk", 0.1}};
  return mix;
}

std::vector<std::string> DatasetConditions() {
  std::vector<std::string> out;
  for (const auto& [name, share] : FieldMix()) out.push_back(name);
  out.push_back("field");
  out.push_back("each");
  return out;
}

std::vector<std::pair<std::string, double>> ParseSplit(const std::string& text) {
  std::vector<std::pair<std::string, double>> out;
  std::stringstream ss(text);
  double total = 0.0;
  for (std::string part; std::getline(ss, part, ',');) {
    const auto colon = part.find(':');
    char* end = nullptr;
    const double f = colon == std::string::npos ? 0.0 : std::strtod(part.c_str() + colon + 1, &end);
    if (colon == 0 || colon == std::string::npos || !end || *end != '\0' || !(f > 0.0)) {
      throw std::invalid_argument("--split " + text + ": expected name:fraction,... (got '" +
                                  part + "')");
    }
    out.emplace_back(part.substr(0, colon), f);
    total += f;
  }
  if (out.empty() || std::abs(total - 1.0) > 1e-6) {
    throw std::invalid_argument("--split " + text + ": fractions must add up to 1");
  }
  return out;
}

Orchard DatasetOrchard(const Scenario& s, int scene, const std::string& conditions) {
  OrchardConfig c = s.orchard;
  if (conditions == "field") {
    // From the scenario's canopy up to the field's denser ones (a leaf area of 4 - 7 m^2 per
    // metre of row against paper_fankhauser's 1.4 - 2.0; docs/scenarios.md).
    Rng rng(MixSeed(s.seed, 6000011ULL + static_cast<std::uint64_t>(scene)), "dataset.canopy");
    const double more = rng.Uniform(1.0, 2.5);
    if (c.leaves.area_per_metre_m2 > 0.0) c.leaves.area_per_metre_m2 *= more;
    else c.leaves.per_metre *= more;
    if (rng.Bernoulli(0.6)) c.leaves.cluster_leaves = rng.UniformInt(4, 8);
  }
  return GenerateOrchard(c, MixSeed(s.seed, static_cast<std::uint64_t>(scene)));
}

void PrepareDataset(const Scenario& s, const DatasetOptions& opt) {
  if (opt.frames < 1) throw std::invalid_argument("--frames must be at least 1");
  if (opt.frames_per_scene < 1) throw std::invalid_argument("--frames-per-scene must be at least 1");
  const std::vector<std::string> conditions = DatasetConditions();
  if (std::find(conditions.begin(), conditions.end(), opt.conditions) == conditions.end()) {
    throw std::invalid_argument("--conditions " + opt.conditions + ": expected nominal, front_lit, backlit, "
                                "overcast, low_sun, dusk, field or each");
  }
  const fs::path dir(opt.out);
  json manifest = {{"scenario", s.name},
                   {"seed", s.seed},
                   {"frames", opt.frames},
                   {"frames_per_scene", opt.frames_per_scene},
                   {"randomise", opt.randomise},
                   {"split", json::array()},
                   {"format", "pomona-dataset-1"}};
  for (const auto& [name, f] : opt.split) manifest["split"].push_back({name, f});
  if (opt.conditions != "nominal") manifest["conditions"] = opt.conditions;
  const fs::path manifest_path = dir / "dataset.json";
  // A killed run's half-written dataset.json, annotations.json or grasps.json: this process owns
  // the folder now (and a folder that held only such a temporary is as empty as before).
  for (const char* name : {"dataset.json.", "annotations.json.", "grasps.json."}) RemoveTemporaries(dir.string(), name);
  if (fs::exists(manifest_path)) {
    json old = ReadJson(manifest_path);
    json a = old, b = manifest;
    a.erase("frames");
    b.erase("frames");
    if (!opt.resume) {
      throw std::invalid_argument("'" + opt.out +
                                  "' already holds a dataset: use --resume to continue it, or "
                                  "another folder");
    }
    if (a != b) {
      throw std::invalid_argument("--resume: '" + opt.out +
                                  "' holds a dataset of another scenario, seed or split");
    }
  } else if (fs::exists(dir) && !fs::is_empty(dir)) {
    throw std::invalid_argument("'" + opt.out + "' is not empty and holds no Pomona dataset");
  }
  for (const char* sub : {"rgb", "depth", "masks", "labels"}) {
    fs::create_directories(dir / sub);
    RemoveTemporaries((dir / sub).string());  // a killed run's half-written frames
  }
  WriteFileAtomic(manifest_path.string(), manifest.dump(1) + "\n");
}

DatasetResult WriteDatasetFrames(const Scenario& s, const DatasetOptions& opt, int part, int parts,
                                 const std::function<void(int, int)>& progress) {
  if (parts < 1 || part < 0 || part >= parts) {
    throw std::invalid_argument("dataset part " + std::to_string(part) + " of " + std::to_string(parts));
  }
  const fs::path dir(opt.out);
  DatasetResult result;
  const auto t0 = std::chrono::steady_clock::now();
  Renderer renderer;
  int loaded_scene = -1, backdrop_scene = -1;
  Orchard orchard;
  std::vector<int> mine;  // this part's frames
  std::vector<std::string> condition_of(opt.frames);
  for (int i = 0; i < opt.frames; ++i) {
    if ((i / opt.frames_per_scene) % parts != part) continue;
    mine.push_back(i);
    condition_of[i] = FrameCondition(opt, s.seed, i);
  }
  // A scene's frames of one condition one after another: they share the sun, so its shadow map
  // is drawn once for them. A frame does not depend on the order it is written in.
  std::stable_sort(mine.begin(), mine.end(), [&](int a, int b) {
    const int sa = a / opt.frames_per_scene, sb = b / opt.frames_per_scene;
    return sa != sb ? sa < sb : condition_of[a] < condition_of[b];
  });
  int done = 0;
  for (int i : mine) {
    const std::string name = FrameName(i);
    const fs::path label_path = dir / "labels" / (name + ".json");
    if (fs::exists(label_path)) {
      ++result.frames_skipped;
      if (progress) progress(++done, static_cast<int>(mine.size()));
      continue;
    }
    const int scene = i / opt.frames_per_scene;
    if (scene != loaded_scene) {
      orchard = DatasetOrchard(s, scene, opt.conditions);
      renderer.SetScene(orchard);
      loaded_scene = scene;
      backdrop_scene = -1;
    }
    Rng rng(MixSeed(s.seed, 1000003ULL + i), "dataset.frame");
    const bool base = i % 2 == 0;
    const CameraConfig& cam = base ? s.cameras.base : s.cameras.wrist;
    const Eigen::Isometry3d X_WC = SampleView(s, orchard, base, rng);
    const std::string& condition = condition_of[i];
    RenderConfig render = s.render;
    render.randomise = opt.randomise;
    ColourSensorConfig sensor = s.cameras.colour;
    CameraMotion motion;
    Rng field_rng(MixSeed(s.seed, 3000017ULL + i), "dataset.field");
    if (condition != "nominal") {
      render.preset = condition;
      render.field_scene = true;
      sensor.enabled = true;
      if (opt.randomise) {
        // Metering that aims higher or lower (a scene-dependent auto-exposure), and the arm
        // moving at up to 0.3 m/s and 0.5 rad/s while the frame is exposed.
        sensor.ae_target *= std::exp(field_rng.Uniform(std::log(0.5), std::log(1.5)));
        for (int k = 0; k < 3; ++k) {
          motion.linear[k] = field_rng.Uniform(-0.17, 0.17);
          motion.angular[k] = field_rng.Uniform(-0.29, 0.29);
        }
      }
    }
    if (render.field_scene && backdrop_scene != scene) {
      renderer.SetBackdrop(BuildBackdrop(s, orchard, MixSeed(s.seed, 4000037ULL + scene)));
      backdrop_scene = scene;
    }
    // The sun's position once per scene (and condition): its frames share one shadow map.
    Rng sun(MixSeed(s.seed, 5000011ULL + scene), "dataset.sun." + condition);
    renderer.SetLighting(MakeLighting(render, &rng, &sun));
    renderer.SetColourSensor(sensor, field_rng.NextU64(), motion);
    const RgbdFrame frame = renderer.Render(IntrinsicsOf(cam), X_WC, base ? "base" : "wrist");
    Rng noise_rng = rng.Fork("sensor_noise");
    const Image<float> depth = ApplyD435Noise(frame, s.sensor, noise_rng);
    const std::vector<FruitLabel> labels = LabelFrame(frame, orchard);

    json fruits = json::array();
    const int w = frame.intrinsics.width, h = frame.intrinsics.height;
    // Each labelled fruit's mask box (x0, y0, x1, y1), from one pass over the instance ids.
    std::vector<std::array<int, 4>> boxes;
    std::vector<int> slot(instance::kMaxFruit + 1, -1);  // fruit id -> its box
    for (const FruitLabel& l : labels) {
      if (l.visible_pixels < opt.min_visible_pixels) continue;
      slot[l.id] = static_cast<int>(boxes.size());
      boxes.push_back({w, h, -1, -1});
    }
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::uint16_t id = frame.instances.at(x, y);
        if (id > instance::kMaxFruit || slot[id] < 0) continue;
        std::array<int, 4>& box = boxes[slot[id]];
        box = {std::min(box[0], x), std::min(box[1], y), std::max(box[2], x), std::max(box[3], y)};
      }
    }
    for (const FruitLabel& l : labels) {
      if (l.id > instance::kMaxFruit || slot[l.id] < 0) continue;
      const auto [x0, y0, x1, y1] = boxes[slot[l.id]];
      json j = ToJson(l);
      j["mask_bbox"] = {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
      const auto id = static_cast<std::uint16_t>(l.id);
      j["rle"] = {{"size", {h, w}}, {"counts", RleToString(RleRunsOf(frame.instances.data, w, h, id, x0, y0, x1, y1))}};
      fruits.push_back(j);
    }
    WriteRgbPng((dir / "rgb" / (name + ".png")).string(), frame.rgb);
    WriteDepthPng((dir / "depth" / (name + ".png")).string(), depth);
    WritePng16((dir / "masks" / (name + ".png")).string(), frame.instances);
    const json frame_json = {{"index", i},
                             {"file_name", name + ".png"},
                             {"scene", scene},
                             {"split", PickSplit(opt.split, rng.Uniform())},
                             {"condition", condition},
                             {"camera", CameraToJson(frame)},
                             {"fruits", fruits}};
    WriteFileAtomic(label_path.string(), frame_json.dump() + "\n");
    ++result.frames_written;
    if (progress) progress(++done, static_cast<int>(mine.size()));
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

int DatasetFramesDone(const DatasetOptions& opt) {
  int n = 0;
  for (int i = 0; i < opt.frames; ++i) n += fs::exists(fs::path(opt.out) / "labels" / (FrameName(i) + ".json"));
  return n;
}

int AssembleDataset(const Scenario& s, const DatasetOptions& opt) {
  const fs::path dir(opt.out);

  // Assemble the COCO file and the grasp table from every frame's labels.
  json images = json::array(), annotations = json::array(), grasps = json::array();
  int next_annotation = 1;
  for (int i = 0; i < opt.frames; ++i) {
    const json f = ReadJson(dir / "labels" / (FrameName(i) + ".json"));
    const int image_id = i + 1;
    images.push_back({{"id", image_id},
                      {"file_name", f["file_name"]},
                      {"width", f["camera"]["width"]},
                      {"height", f["camera"]["height"]},
                      {"split", f["split"]},
                      {"scene", f["scene"]},
                      {"condition", f.value("condition", "nominal")},
                      {"camera", f["camera"]}});
    for (const json& l : f["fruits"]) {
      const int id = next_annotation++;
      annotations.push_back({{"id", id},
                             {"image_id", image_id},
                             {"category_id", 1},
                             {"segmentation", l["rle"]},
                             {"area", l["visible_pixels"]},
                             {"bbox", l["mask_bbox"]},
                             {"amodal_bbox", l["bbox"]},
                             {"iscrowd", 0},
                             {"fruit_id", l["id"]}});
      grasps.push_back({{"annotation_id", id},
                        {"image_id", image_id},
                        {"fruit_id", l["id"]},
                        {"centre_camera", l["centre_camera"]},
                        {"centre_world", l["centre_world"]},
                        {"approach_camera", l["approach_camera"]},
                        {"approach_world", l["approach_world"]},
                        {"euler", l["euler"]},
                        {"distance_m", l["distance_m"]},
                        {"visible_fraction", l["visible_fraction"]},
                        {"grasp_clearance_m", l["grasp_clearance_m"]}});
    }
  }
  const json coco = {{"info", {{"description", "Pomona synthetic apple orchard"},
                               {"scenario", s.name}, {"seed", s.seed}}},
                     {"images", images},
                     {"annotations", annotations},
                     {"categories", {{{"id", 1}, {"name", "apple"}, {"supercategory", "fruit"}}}}};
  WriteFileAtomic((dir / "annotations.json").string(), coco.dump() + "\n");
  WriteFileAtomic((dir / "grasps.json").string(), json{{"grasps", grasps}}.dump() + "\n");
  return static_cast<int>(annotations.size());
}

DatasetResult WriteDataset(const Scenario& s, const DatasetOptions& opt,
                           const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  PrepareDataset(s, opt);
  DatasetResult result = WriteDatasetFrames(s, opt, 0, 1, progress);
  result.annotations = AssembleDataset(s, opt);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace pomona
