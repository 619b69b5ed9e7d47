// How much the ground-truth grasp approach (sim/labels.h) owes to the candidate directions it
// is chosen from: for every fruit of N orchard sections within 2 m of the base camera, the
// angle between the label and the same label chosen from the spiral turned 1.3 rad about the
// line of sight, and from 960 candidates instead of 240. Their RMSE is the label's own
// resolution, a floor under any estimator's orientation RMSE against it.
//
//   build/bin/pomona_label_resolution [SCENARIO] [SECTIONS]   (default paper_fankhauser, 20)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include "common/scenario.h"
#include "sim/camera_rig.h"
#include "sim/labels.h"
#include "sim/orchard_generator.h"

int main(int argc, char** argv) {
  using namespace pomona;
  try {
    const std::string path = argc > 1 ? argv[1] : POMONA_SOURCE_DIR "/scenarios/paper_fankhauser.yaml";
    const int sections = argc > 2 ? std::atoi(argv[2]) : 20;
    if (sections < 1) throw std::invalid_argument("SECTIONS must be a positive number");
    const Scenario s = LoadScenario(path);
    const Eigen::Isometry3d X_WC = BaseCameraPose(s);
    auto deg2 = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      const double t = std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / M_PI;
      return t * t;
    };
    double turned = 0, denser = 0, sight = 0;
    int n = 0;
    for (int k = 0; k < sections; ++k) {
      const Orchard o = GenerateOrchard(s.orchard, s.seed + 1000 + static_cast<std::uint64_t>(k));
      for (const Fruit& f : o.fruits) {
        if ((f.centre - X_WC.translation()).norm() > 2.0) continue;
        const Eigen::Vector3d a = GroundTruthGrasp(o, f.centre, f.radius, X_WC).approach_world;
        turned += deg2(a, GroundTruthGrasp(o, f.centre, f.radius, X_WC, kApproachSamples, 1.3).approach_world);
        denser += deg2(a, GroundTruthGrasp(o, f.centre, f.radius, X_WC, 4 * kApproachSamples, 0.7).approach_world);
        sight += deg2(a, (f.centre - X_WC.translation()).normalized());
        ++n;
      }
    }
    if (n == 0) throw std::invalid_argument("no fruit within 2 m of the base camera");
    std::printf("%d fruit of %d sections: label moved by %.1f deg RMSE with the spiral turned, %.1f deg with 960 "
                "candidates; the line of sight is %.1f deg RMSE from it\n",
                n, sections, std::sqrt(turned / n), std::sqrt(denser / n), std::sqrt(sight / n));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomona_label_resolution: %s\n", e.what());
    return 2;
  }
}
