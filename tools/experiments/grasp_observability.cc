// How much of the ground-truth approach (sim/labels.h) a camera can see: on a labelled dataset,
// the label's rule (RefinedApproach, the same gripper cylinder and clearances) run on what the
// frame shows instead of the orchard's true wood, at the true centre, set against the label:
//   - the depth points of the wood and trellis pixels as the estimator gets them (SplitPixels:
//     the renderer's labels, less the pixels whose depth their neighbours do not share; the
//     fruit's stems are drawn as wood);
//   - the label's own obstacles (branches, spurs, posts and wires of the orchard section the
//     frame was rendered from, regenerated from the dataset's manifest) sampled on their
//     surfaces, those the camera sees (the pixel shows wood or trellis at their depth), the
//     whole of each segment and of each limb the camera sees any part of (partly hidden wood
//     completed: what an estimator that knew the wood's shape could at best recover), and all
//     of them (which checks the sampling: near the label itself).
// The part of the label the visible ones miss is wood the view does not show (behind leaves,
// fruit or the fruit itself); an estimator that sees only the frame has no direct evidence of
// it, and of the wood it shows no part of, not even indirect evidence. Beside them, on the same
// fruit: the A3N grasp net's error, the rule run at the net's centre, and the line of sight
// itself; each for all fruit and split by whether the label is the line of sight, and a turned
// one by whether it found the safe clearance (an opening the gripper fits) or, crowded, follows
// the best clearance there is; and the fruit whose label the visible part of its obstacles sets
// (the rule on it within 2 deg of the label), all and those turned, and the rest.
//
//   pomona_grasp_observability --data DIR [--grasp MODEL.pt] [--max-frames N] [--scenario YAML]

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "common/grasp_geometry.h"
#include "perception/a3n/a3n_perception.h"
#include "perception/a3n/dataset.h"
#include "perception/a3n/evaluation.h"
#include "perception/grasp_estimator.h"
#include "perception/point_cloud.h"
#include "sim/dataset_writer.h"

using namespace pomona;

namespace {

// The label's rule on points, by the classical estimator's clearance from them; depth points
// first go through its filter (CylinderObstacles: no flying pixels of the fruit's rim).
Eigen::Vector3d RuleOnPoints(const Points& obstacles, const Eigen::Vector3d& centre, double radius,
                             const Eigen::Vector3d& sight, bool depth_points = true) {
  const Points near = depth_points ? CylinderObstacles(obstacles, centre, radius, sight) : obstacles;
  return RefinedApproach(sight, [&](const Eigen::Vector3d& d, double below, double) {
    return CylinderClearance(near, centre, radius, d, below);
  });
}

// The orchard's obstacles (sim/labels.h: branches, spurs, posts, wires) in one list.
std::vector<Segment> ObstacleSegments(const Orchard& o) {
  std::vector<Segment> out(o.branches);
  out.insert(out.end(), o.posts.begin(), o.posts.end());
  out.insert(out.end(), o.wires.begin(), o.wires.end());
  return out;
}

// For each of `segments`, its limb: the run of segments joined end to start (a leader or a
// lateral, as the generator builds them), numbered by its first segment.
std::vector<int> Limbs(const std::vector<Segment>& segments) {
  std::vector<int> limb(segments.size());
  for (size_t k = 0; k < segments.size(); ++k) {
    const bool joined = k > 0 && (segments[k].p0 - segments[k - 1].p1).norm() < 1e-9;
    limb[k] = joined ? limb[k - 1] : static_cast<int>(k);
  }
  return limb;
}

// Surface points of `segments` within `reach` of c, as the label's capsules (the largest radius
// throughout): rings of 12 every 4 mm along each segment, and on each end's cap rings at 30 and
// 60 deg and its pole; `segment_of` gets each point's segment index.
Points ObstacleSurface(const std::vector<Segment>& segments, const Eigen::Vector3d& c, double reach,
                       std::vector<int>* segment_of) {
  Points out;
  segment_of->clear();
  for (size_t index = 0; index < segments.size(); ++index) {
    const Segment& s = segments[index];
    const double r = s.max_radius();
    if (DistanceToAxis(s, c) > reach + r) continue;
    const Eigen::Vector3d axis = (s.p1 - s.p0).normalized();
    const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
    auto ring = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& along, double polar) {
      if ((p - c).norm() > reach + r) return;
      if (polar == 0.0) {
        out.push_back(p + r * along);
        segment_of->push_back(static_cast<int>(index));
        return;
      }
      for (int k = 0; k < 12; ++k) {
        const double phi = k * M_PI / 6.0;
        out.push_back(p + r * (std::cos(polar) * along + std::sin(polar) * (std::cos(phi) * u + std::sin(phi) * v)));
        segment_of->push_back(static_cast<int>(index));
      }
    };
    const int steps = std::max(1, static_cast<int>(std::ceil(s.length() / 0.004)));
    for (int i = 0; i <= steps; ++i) ring(s.p0 + static_cast<double>(i) / steps * (s.p1 - s.p0), axis, M_PI / 2.0);
    for (const auto& [end, out_dir] : {std::pair{s.p0, Eigen::Vector3d(-axis)}, std::pair{s.p1, axis}}) {
      for (double polar : {0.0, M_PI / 6.0, M_PI / 3.0}) ring(end, out_dir, polar);
    }
  }
  return out;
}

// Whether the frame shows each of `points`: in the image, on a wood or trellis pixel whose depth
// is within 15 mm of its own (a branch's far side counts with its near one).
std::vector<bool> SeenIn(const RgbdFrame& f, const Points& points) {
  std::vector<bool> out(points.size(), false);
  const Eigen::Isometry3d X_CW = f.X_WC.inverse();
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d q = X_CW * points[i];
    if (q.z() <= 0.0) continue;
    const Eigen::Vector2d uv = f.intrinsics.Project(q);
    const int x = static_cast<int>(std::floor(uv.x())), y = static_cast<int>(std::floor(uv.y()));
    if (x < 0 || y < 0 || x >= f.intrinsics.width || y >= f.intrinsics.height) continue;
    const std::uint16_t id = f.instances.at(x, y);
    const float depth = f.depth.at(x, y);
    out[i] = (id == instance::kWood || id == instance::kTrellis) && depth > 0.0f && std::abs(q.z() - depth) < 0.015;
  }
  return out;
}

// The points of the obstacles whose `part` (a segment, or a limb) the frame shows any point of.
Points WholeWhereSeen(const Points& points, const std::vector<bool>& seen, const std::vector<int>& part) {
  std::set<int> shown;
  for (size_t i = 0; i < points.size(); ++i) {
    if (seen[i]) shown.insert(part[i]);
  }
  Points out;
  for (size_t i = 0; i < points.size(); ++i) {
    if (shown.count(part[i])) out.push_back(points[i]);
  }
  return out;
}

// RMSE (deg) of each answer over a group of fruit: [0] the rule on the visible wood pixels at the
// true centre, [1] the net, [2] the rule at the net's centre, [3] the line of sight, [4] the rule
// on the visible part of the label's own obstacles, [5] on those whole segments (15 cm pieces)
// and [6] whole limbs (a leader, a lateral, a spur, a post or wire) the frame shows any part of
// (partly seen wood completed, as an estimator that knew the wood's shape might), [7] on all of
// them; and against [4]'s answer instead of the label (a label the frame's view would set):
// [8] the net, [9] the rule on the wood pixels, [10] the line of sight.
constexpr int kAnswers = 11;
struct Group {
  double sum2[kAnswers] = {};
  int n = 0;
  void Add(const double* e) {
    for (int k = 0; k < kAnswers; ++k) sum2[k] += e[k] * e[k];
    ++n;
  }
  double Rmse(int k) const { return n ? std::sqrt(sum2[k] / n) : 0.0; }
};

struct Bin {
  const char* name;
  a3n::DistanceBin range;
  // turned: the label more than 2 deg off the line of sight; of those, crowded: its clearance
  // short of the safe one (less the label's 1 mm) by more than half a millimetre.
  Group all, straight, turned, opening, crowded;
  // shown: the rule on the visible part of the label's obstacles within 2 deg of the label (the
  // frame shows what sets it); of those, the turned ones; hidden: the rest.
  Group shown, shown_turned, hidden;
};

// Prints the table for the dataset in `data`, written from the scenario at `scenario_path`
// ("" = scenarios/NAME.yaml of its manifest).
void Report(const std::string& data, const std::string& grasp, std::string scenario_path, int max_frames) {
  const a3n::DatasetReader reader(data);
  nlohmann::json manifest;
  std::ifstream(std::filesystem::path(data) / "dataset.json") >> manifest;
  if (scenario_path.empty()) {
    scenario_path = POMONA_SOURCE_DIR "/scenarios/" + manifest.at("scenario").get<std::string>() + ".yaml";
  }
  Scenario scenario = LoadScenario(scenario_path);
  scenario.seed = manifest.at("seed").get<std::uint64_t>();
  const int frames_per_scene = manifest.at("frames_per_scene").get<int>();
  int loaded_scene = -1;
  std::vector<Fruit> fruits;
  std::vector<Segment> segments;
  std::vector<int> limbs;
  a3n::A3nGraspEstimator net(grasp);
  std::vector<Bin> bins = {{"0.4 m", a3n::kBin04, {}, {}, {}, {}, {}, {}, {}, {}}, {"0.8 m", a3n::kBin08, {}, {}, {}, {}, {}, {}, {}, {}}};
  std::vector<int> frames = reader.Frames();
  if (static_cast<int>(frames.size()) > max_frames) frames.resize(static_cast<size_t>(max_frames));
  for (int index : frames) {
    const RgbdFrame f = reader.LoadFrame(index);
    if (index / frames_per_scene != loaded_scene) {
      loaded_scene = index / frames_per_scene;
      const Orchard orchard = DatasetOrchard(scenario, loaded_scene, manifest.value("conditions", "nominal"));
      fruits = orchard.fruits;
      segments = ObstacleSegments(orchard);
      limbs = Limbs(segments);
    }
    const auto& label = reader.Label(index);
    const a3n::LabelledPixels pixels = a3n::SplitPixels(f);
    // The net's obstacles are eval's (IsGraspObstacle); the rule's what the label counts.
    const Points env_W = BackProject(f, pixels.obstacles);
    const Points foliage_W = VoxelDownsample(BackProject(f, pixels.foliage), kFoliageVoxel);
    std::vector<int> wood;
    for (int i : pixels.obstacles) {
      if (f.instances.data[static_cast<size_t>(i)] != instance::kGround) wood.push_back(i);
    }
    const Points wood_W = BackProject(f, wood);
    const Eigen::Vector3d eye = f.X_WC.translation();
    for (const auto& fl : label.fruits) {
      Bin* bin = nullptr;
      for (Bin& b : bins) {
        if (b.range.Holds(fl.distance_m)) bin = &b;
      }
      if (!bin) continue;
      const std::vector<int>& px = pixels.fruit.at(fl.id);
      const Points fruit_W = BackProject(f, px);
      if (fruit_W.size() < a3n::kMinGraspPoints) continue;
      const Eigen::Vector3d centre = f.X_WC * fl.centre_C, truth = f.X_WC.linear() * fl.approach_C;
      double radius = 0.0;
      for (const auto& p : fruit_W) radius += (p - centre).norm();
      radius /= static_cast<double>(fruit_W.size());
      const Points near_wood = Neighbourhood(wood_W, centre, 0.45);
      const Eigen::Vector3d sight = (centre - eye).normalized();
      const auto fruit_it = std::find_if(fruits.begin(), fruits.end(), [&](const Fruit& o) { return o.id == fl.id; });
      if (fruit_it == fruits.end() || (fruit_it->centre - centre).norm() > 1e-3) {
        throw std::runtime_error("frame " + std::to_string(index) + ": fruit " + std::to_string(fl.id) +
                                 " is not where the regenerated orchard has it: another scenario than " + scenario_path + "?");
      }
      const Fruit& fruit = *fruit_it;
      std::vector<int> segment_of, limb_of;
      const Points truth_wood = ObstacleSurface(segments, centre, 0.45, &segment_of);
      const std::vector<bool> seen = SeenIn(f, truth_wood);
      Points seen_wood;
      for (size_t i = 0; i < truth_wood.size(); ++i) {
        if (seen[i]) seen_wood.push_back(truth_wood[i]);
        limb_of.push_back(limbs[static_cast<size_t>(segment_of[i])]);
      }
      // The net's input as `pomona eval` gives it: the obstacles (and leaves) within 0.3 m of the points' mean.
      Detection det;
      det.label = fl.id;
      det.pixels = px;
      det.box = fl.box;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& p : fruit_W) mean += p;
      mean /= static_cast<double>(fruit_W.size());
      const GraspEstimate g = net.Estimate(
          GraspInput{&f, &det, fruit_W, Neighbourhood(env_W, mean, 0.3), Neighbourhood(foliage_W, mean, 0.3)});
      if (!g.ok) continue;
      const Eigen::Vector3d shown = RuleOnPoints(seen_wood, centre, fruit.radius, sight, false);
      const Eigen::Vector3d on_pixels = RuleOnPoints(near_wood, centre, radius, sight);
      const double e[kAnswers] = {
          ApproachAngleDeg(on_pixels, truth), ApproachAngleDeg(g.approach_W, truth),
          ApproachAngleDeg(RuleOnPoints(near_wood, g.centre_W, g.radius, (g.centre_W - eye).normalized()), truth),
          ApproachAngleDeg(sight, truth),
          ApproachAngleDeg(shown, truth),
          ApproachAngleDeg(RuleOnPoints(WholeWhereSeen(truth_wood, seen, segment_of), centre, fruit.radius, sight, false), truth),
          ApproachAngleDeg(RuleOnPoints(WholeWhereSeen(truth_wood, seen, limb_of), centre, fruit.radius, sight, false), truth),
          ApproachAngleDeg(RuleOnPoints(truth_wood, centre, fruit.radius, sight, false), truth),
          ApproachAngleDeg(g.approach_W, shown), ApproachAngleDeg(on_pixels, shown), ApproachAngleDeg(sight, shown)};
      bin->all.Add(e);
      if (e[3] > 2.0) {
        bin->turned.Add(e);
        (fl.grasp_clearance_m < kSafeClearance - 0.0015 ? bin->crowded : bin->opening).Add(e);
      } else {
        bin->straight.Add(e);
      }
      if (e[4] <= 2.0) {
        bin->shown.Add(e);
        if (e[3] > 2.0) bin->shown_turned.Add(e);
      } else {
        bin->hidden.Add(e);
      }
    }
  }
  std::printf("| distance | label | fruit | rule on the wood pixels, true centre | A3N net | rule at the net's centre | "
              "line of sight | rule on the label's obstacles the frame shows | on the segments it shows any of | on the limbs it shows any of | on all of them | against the rule on the obstacles the frame shows: A3N net | rule on the wood pixels | line of sight |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Bin& b : bins) {
    for (const auto& [name, g] : {std::pair<const char*, const Group*>{"all", &b.all}, {"on the line of sight", &b.straight},
                                  {"turned off it", &b.turned}, {"turned, to an opening", &b.opening},
                                  {"turned, crowded", &b.crowded}, {"set by the obstacles the frame shows", &b.shown},
                                  {"turned, by the obstacles the frame shows", &b.shown_turned},
                                  {"not set by them", &b.hidden}}) {
      std::printf("| %s | %s | %d |", b.name, name, g->n);
      for (int k = 0; k < kAnswers; ++k) std::printf(" %.1f |", g->Rmse(k));
      std::printf("\n");
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"How much of the ground-truth approach the frame's visible obstacles determine"};
  std::string data, grasp = a3n::DefaultGraspModel();
  std::string scenario_path;
  int max_frames = 300;
  app.add_option("--data", data, "labelled dataset (pomona dataset)")->required();
  app.add_option("--scenario", scenario_path,
                 "the scenario the dataset was written from (default: scenarios/NAME.yaml of its manifest)");
  app.add_option("--grasp", grasp, "A3N grasp weights, compared on the same fruit")->capture_default_str();
  app.add_option("--max-frames", max_frames, "frames read, at most");
  CLI11_PARSE(app, argc, argv);
  try {
    Report(data, grasp, scenario_path, max_frames);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomona_grasp_observability: %s\n", e.what());
    return 2;
  }
  return 0;
}
