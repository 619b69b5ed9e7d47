// How much of the ground-truth approach (sim/labels.h) a camera can see: on a labelled dataset,
// the label's rule (RefinedApproach, the same gripper cylinder and clearances) run on what the
// frame shows instead of the orchard's true wood, at the true centre, set against the label:
//   - the depth points of the wood and trellis pixels as the estimator gets them (SplitPixels:
//     the renderer's labels, less the pixels whose depth their neighbours do not share; the
//     fruit's stems are drawn as wood);
//   - the label's own obstacles (branches, spurs, posts and wires of the orchard section the
//     frame was rendered from, regenerated from the dataset's manifest) sampled on their
//     surfaces, those the camera sees (the pixel shows wood or trellis at their depth), and all
//     of them (which checks the sampling: near the label itself).
// The part of the label the visible ones miss is wood the view does not show (behind leaves,
// fruit or the fruit itself); an estimator that sees only the frame has no direct evidence of
// it. Beside them, on the same fruit: the A3N grasp net's error, the rule run at the net's
// centre, and the line of sight itself; each for all fruit and split by whether the label is the
// line of sight, and a turned one by whether it found the safe clearance (an opening the gripper
// fits) or, crowded, follows the best clearance there is; and the fruit whose label the visible
// part of its obstacles sets (the rule on it within 2 deg of the label), all and those turned,
// and the rest.
//
//   pomona_grasp_observability --data DIR [--grasp MODEL.pt] [--max-frames N] [--scenario YAML]

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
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
  return RefinedApproach(sight, [&](const Eigen::Vector3d& d, double below) {
    return CylinderClearance(near, centre, radius, d, below);
  });
}

// Surface points of the orchard's obstacles (sim/labels.h: branches, spurs, posts, wires) within
// `reach` of c, as the label's capsules (the largest radius throughout): rings of 12 every 4 mm
// along each segment, and on each end's cap rings at 30 and 60 deg and its pole.
Points ObstacleSurface(const Orchard& o, const Eigen::Vector3d& c, double reach) {
  Points out;
  for (const std::vector<Segment>* list : {&o.branches, &o.posts, &o.wires}) {
    for (const Segment& s : *list) {
      const double r = s.max_radius();
      if (DistanceToAxis(s, c) > reach + r) continue;
      const Eigen::Vector3d axis = (s.p1 - s.p0).normalized();
      const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
      auto ring = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& along, double polar) {
        if ((p - c).norm() > reach + r) return;
        if (polar == 0.0) {
          out.push_back(p + r * along);
          return;
        }
        for (int k = 0; k < 12; ++k) {
          const double phi = k * M_PI / 6.0;
          out.push_back(p + r * (std::cos(polar) * along + std::sin(polar) * (std::cos(phi) * u + std::sin(phi) * v)));
        }
      };
      const int steps = std::max(1, static_cast<int>(std::ceil(s.length() / 0.004)));
      for (int i = 0; i <= steps; ++i) ring(s.p0 + static_cast<double>(i) / steps * (s.p1 - s.p0), axis, M_PI / 2.0);
      for (const auto& [end, out_dir] : {std::pair{s.p0, Eigen::Vector3d(-axis)}, std::pair{s.p1, axis}}) {
        for (double polar : {0.0, M_PI / 6.0, M_PI / 3.0}) ring(end, out_dir, polar);
      }
    }
  }
  return out;
}

// Those of `points` the frame shows: in the image, on a wood or trellis pixel whose depth is
// within 15 mm of theirs (a branch's far side counts with its near one).
Points SeenIn(const RgbdFrame& f, const Points& points) {
  Points out;
  const Eigen::Isometry3d X_CW = f.X_WC.inverse();
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = X_CW * p;
    if (q.z() <= 0.0) continue;
    const Eigen::Vector2d uv = f.intrinsics.Project(q);
    const int x = static_cast<int>(std::floor(uv.x())), y = static_cast<int>(std::floor(uv.y()));
    if (x < 0 || y < 0 || x >= f.intrinsics.width || y >= f.intrinsics.height) continue;
    const std::uint16_t id = f.instances.at(x, y);
    const float depth = f.depth.at(x, y);
    if ((id == instance::kWood || id == instance::kTrellis) && depth > 0.0f && std::abs(q.z() - depth) < 0.015) {
      out.push_back(p);
    }
  }
  return out;
}

// RMSE (deg) of each answer over a group of fruit: [0] the rule on the visible wood pixels at the
// true centre, [1] the net, [2] the rule at the net's centre, [3] the line of sight, [4] the rule
// on the visible part of the label's own obstacles, [5] on all of them.
constexpr int kAnswers = 6;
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
  double lo, hi;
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
  Orchard orchard;
  a3n::A3nGraspEstimator net(grasp);
  std::vector<Bin> bins = {{"0.4 m", 0.25, 0.55, {}, {}, {}, {}, {}, {}, {}, {}}, {"0.8 m", 0.65, 0.95, {}, {}, {}, {}, {}, {}, {}, {}}};
  std::vector<int> frames = reader.Frames();
  if (static_cast<int>(frames.size()) > max_frames) frames.resize(static_cast<size_t>(max_frames));
  for (int index : frames) {
    const RgbdFrame f = reader.LoadFrame(index);
    if (index / frames_per_scene != loaded_scene) {
      loaded_scene = index / frames_per_scene;
      orchard = DatasetOrchard(scenario, loaded_scene);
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
        if (fl.distance_m >= b.lo && fl.distance_m < b.hi) bin = &b;
      }
      if (!bin) continue;
      const std::vector<int>& px = pixels.fruit.at(fl.id);
      const Points fruit_W = BackProject(f, px);
      if (fruit_W.size() < 30) continue;
      const Eigen::Vector3d centre = f.X_WC * fl.centre_C, truth = f.X_WC.linear() * fl.approach_C;
      double radius = 0.0;
      for (const auto& p : fruit_W) radius += (p - centre).norm();
      radius /= static_cast<double>(fruit_W.size());
      const Points near_wood = Neighbourhood(wood_W, centre, 0.45);
      const Eigen::Vector3d sight = (centre - eye).normalized();
      const auto fruit_it = std::find_if(orchard.fruits.begin(), orchard.fruits.end(),
                                         [&](const Fruit& o) { return o.id == fl.id; });
      if (fruit_it == orchard.fruits.end() || (fruit_it->centre - centre).norm() > 1e-3) {
        throw std::runtime_error("frame " + std::to_string(index) + ": fruit " + std::to_string(fl.id) +
                                 " is not where the regenerated orchard has it: another scenario than " + scenario_path + "?");
      }
      const Fruit& fruit = *fruit_it;
      const Points truth_wood = ObstacleSurface(orchard, centre, 0.45);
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
      const double e[kAnswers] = {
          ApproachAngleDeg(RuleOnPoints(near_wood, centre, radius, sight), truth), ApproachAngleDeg(g.approach_W, truth),
          ApproachAngleDeg(RuleOnPoints(near_wood, g.centre_W, g.radius, (g.centre_W - eye).normalized()), truth),
          ApproachAngleDeg(sight, truth),
          ApproachAngleDeg(RuleOnPoints(SeenIn(f, truth_wood), centre, fruit.radius, sight, false), truth),
          ApproachAngleDeg(RuleOnPoints(truth_wood, centre, fruit.radius, sight, false), truth)};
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
              "line of sight | rule on the label's obstacles the frame shows | on all of them |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const Bin& b : bins) {
    for (const auto& [name, g] : {std::pair<const char*, const Group*>{"all", &b.all}, {"on the line of sight", &b.straight},
                                  {"turned off it", &b.turned}, {"turned, to an opening", &b.opening},
                                  {"turned, crowded", &b.crowded}, {"set by the obstacles the frame shows", &b.shown},
                                  {"turned, by the obstacles the frame shows", &b.shown_turned},
                                  {"not set by them", &b.hidden}}) {
      std::printf("| %s | %s | %d | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |\n", b.name, name, g->n, g->Rmse(0),
                  g->Rmse(1), g->Rmse(2), g->Rmse(3), g->Rmse(4), g->Rmse(5));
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
