// How much the ground-truth grasp approach (sim/labels.h) owes to the candidate directions it
// starts from: for every fruit of N orchard sections within 2 m of the base camera, the angle
// between the label and the rule's pick among 240 candidates, among the same spiral turned 1.3
// rad about the line of sight, and among 3840 candidates; and the same for the unrefined pick
// among 240 against the turned and the denser ones. Those RMSEs are a label's own resolution, a
// floor under any estimator's orientation RMSE against it.
//
//   build/bin/pomona_label_resolution [SCENARIO] [SECTIONS]   (default paper_fankhauser, 20)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include "common/grasp_geometry.h"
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
      const double t = ApproachAngleDeg(a, b);
      return t * t;
    };
    // Sums of squared angles: the refined label against the picks among 240, 240 turned and
    // 3840 candidates; the pick among 240 against 240 turned and 3840; the line of sight.
    double refined[3] = {0, 0, 0}, picked[2] = {0, 0}, sight = 0;
    int n = 0;
    for (int k = 0; k < sections; ++k) {
      const Orchard o = GenerateOrchard(s.orchard, s.seed + 1000 + static_cast<std::uint64_t>(k));
      for (const Fruit& f : o.fruits) {
        if ((f.centre - X_WC.translation()).norm() > 2.0) continue;
        const Eigen::Vector3d a = GroundTruthGrasp(o, f.centre, f.radius, X_WC).approach_W;
        const Eigen::Vector3d picks[3] = {
            CandidateGrasp(o, f.centre, f.radius, X_WC, kApproachSamples, 0.0).approach_W,
            CandidateGrasp(o, f.centre, f.radius, X_WC, kApproachSamples, 1.3).approach_W,
            CandidateGrasp(o, f.centre, f.radius, X_WC, 16 * kApproachSamples, 0.7).approach_W};
        for (int i = 0; i < 3; ++i) refined[i] += deg2(a, picks[i]);
        for (int i = 0; i < 2; ++i) picked[i] += deg2(picks[0], picks[i + 1]);
        sight += deg2(a, (f.centre - X_WC.translation()).normalized());
        ++n;
      }
    }
    if (n == 0) throw std::invalid_argument("no fruit within 2 m of the base camera");
    auto rms = [&](double sum) { return std::sqrt(sum / n); };
    std::printf("%d fruit of %d sections, RMSE in deg:\n"
                "  label (refined) against the pick among 240 candidates %.1f, the spiral turned %.1f, "
                "3840 candidates %.1f\n"
                "  pick among 240 against the spiral turned %.1f, 3840 candidates %.1f\n"
                "  the line of sight from the label %.1f\n",
                n, sections, rms(refined[0]), rms(refined[1]), rms(refined[2]), rms(picked[0]), rms(picked[1]),
                rms(sight));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomona_label_resolution: %s\n", e.what());
    return 2;
  }
}
