// How much of the ground-truth approach (sim/labels.h) a camera can see: on a labelled dataset,
// the label's rule (RefinedApproach, the same gripper cylinder and clearances) run on the depth
// points of the wood and trellis the frame shows (the renderer's labels; the fruit's stems are
// drawn as wood) instead of the orchard's true wood, at the true centre, set against the label.
// The part of the label this misses is wood the view does not show (behind leaves, fruit or the
// fruit itself); an estimator that sees only the frame has no direct
// evidence of it. Beside it, on the same fruit: the A3N grasp net's error, the rule run at the
// net's centre, and the line of sight itself; each for all fruit and split by whether the label
// is the line of sight, and a turned one by whether it found the safe clearance (an opening the
// gripper fits) or, crowded, follows the best clearance there is.
//
//   pomona_grasp_observability --data DIR [--grasp MODEL.pt] [--max-frames N]

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>

#include "common/grasp_geometry.h"
#include "perception/a3n/a3n_perception.h"
#include "perception/a3n/dataset.h"
#include "perception/a3n/evaluation.h"
#include "perception/grasp_estimator.h"
#include "perception/point_cloud.h"

using namespace pomona;

namespace {

// The label's rule on points, by the classical estimator's clearance from them.
Eigen::Vector3d RuleOnPoints(const Points& obstacles, const Eigen::Vector3d& centre, double radius,
                             const Eigen::Vector3d& sight) {
  const Points near = CylinderObstacles(obstacles, centre, radius, sight);
  return RefinedApproach(sight, [&](const Eigen::Vector3d& d, double below) {
    return CylinderClearance(near, centre, radius, d, below);
  });
}

// RMSE (deg) of each answer over a group of fruit: [0] the rule on the visible wood at the true
// centre, [1] the net, [2] the rule at the net's centre, [3] the line of sight.
struct Group {
  double sum2[4] = {0, 0, 0, 0};
  int n = 0;
  void Add(const double* e) {
    for (int k = 0; k < 4; ++k) sum2[k] += e[k] * e[k];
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
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"How much of the ground-truth approach the frame's visible obstacles determine"};
  std::string data, grasp = a3n::DefaultGraspModel();
  int max_frames = 300;
  app.add_option("--data", data, "labelled dataset (pomona dataset)")->required();
  app.add_option("--grasp", grasp, "A3N grasp weights, compared on the same fruit")->capture_default_str();
  app.add_option("--max-frames", max_frames, "frames read, at most");
  CLI11_PARSE(app, argc, argv);

  const a3n::DatasetReader reader(data);
  a3n::A3nGraspEstimator net(grasp);
  std::vector<Bin> bins = {{"0.4 m", 0.25, 0.55, {}, {}, {}, {}, {}}, {"0.8 m", 0.65, 0.95, {}, {}, {}, {}, {}}};
  std::vector<int> frames = reader.Frames();
  if (static_cast<int>(frames.size()) > max_frames) frames.resize(static_cast<size_t>(max_frames));
  for (int index : frames) {
    const RgbdFrame f = reader.LoadFrame(index);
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
      const double e[4] = {ApproachAngleDeg(RuleOnPoints(near_wood, centre, radius, sight), truth), ApproachAngleDeg(g.approach_W, truth),
                           ApproachAngleDeg(RuleOnPoints(near_wood, g.centre_W, g.radius, (g.centre_W - eye).normalized()), truth),
                           ApproachAngleDeg(sight, truth)};
      bin->all.Add(e);
      if (e[3] > 2.0) {
        bin->turned.Add(e);
        (fl.grasp_clearance_m < kSafeClearance - 0.0015 ? bin->crowded : bin->opening).Add(e);
      } else {
        bin->straight.Add(e);
      }
    }
  }
  std::printf("| distance | label | fruit | rule on the visible wood, true centre | A3N net | rule at the net's centre | line of sight |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const Bin& b : bins) {
    for (const auto& [name, g] : {std::pair<const char*, const Group*>{"all", &b.all}, {"on the line of sight", &b.straight},
                                  {"turned off it", &b.turned}, {"turned, to an opening", &b.opening},
                                  {"turned, crowded", &b.crowded}}) {
      std::printf("| %s | %s | %d | %.1f | %.1f | %.1f | %.1f |\n", b.name, name, g->n, g->Rmse(0), g->Rmse(1),
                  g->Rmse(2), g->Rmse(3));
    }
  }
  return 0;
}
