#include <cstdio>

#include <filesystem>
#include <memory>

#include "planning/urdf_loader.h"
#include "sim/camera_rig.h"
#include "sim/image_io.h"
#include "sim/renderer.h"
#include "sim/orchard_generator.h"
#include "tools/commands.h"
#include "tools/oracle_pick.h"
#include "tools/scenario_args.h"

namespace pomona {

void AddPickCommand(CLI::App& app, int& code) {
  struct Options {
    ScenarioArgs scenario;
    std::string fruit;
    bool oracle = false;
    bool json = false;
    std::string render;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "pick", "Pick fruit physically with ground-truth poses: approach, grasp, twist, pull, bin");
  opts->scenario.AddTo(*sub);
  sub->add_option("--fruit", opts->fruit, "fruit id (as in `pomona orchard`) or 'all'")->required();
  sub->add_flag("--oracle", opts->oracle, "use ground-truth fruit poses and approaches (required)");
  sub->add_flag("--json", opts->json, "print one JSON object per fruit");
  sub->add_option("--render", opts->render,
                  "write pictures of the first pick (overview and wrist camera) to this folder")
      ->type_name("DIR");
  sub->callback([opts, &code] {
    if (!opts->oracle) {
      throw std::invalid_argument("pick: only --oracle is available (perception is not wired yet)");
    }
    const Scenario s = opts->scenario.Load();
    const Orchard orchard = GenerateOrchard(s.orchard, s.seed);
    std::vector<int> targets;
    if (opts->fruit == "all") {
      for (size_t i = 0; i < orchard.fruits.size(); ++i) targets.push_back(static_cast<int>(i));
    } else {
      char* end = nullptr;
      const long id = std::strtol(opts->fruit.c_str(), &end, 10);
      if (!end || *end != '\0' || id < 1 || id > static_cast<long>(orchard.fruits.size())) {
        throw std::invalid_argument("--fruit " + opts->fruit + ": expected 'all' or an id in [1, " +
                                    std::to_string(orchard.fruits.size()) + "]");
      }
      targets.push_back(static_cast<int>(id - 1));
    }
    World world(orchard, s.physics);
    const RobotModel model = LoadUrdfFile(Ur5UrdfPath());
    const Ur5Ik ik;
    SimRobot robot(world, model, ArmBasePose(s), s.gripper, HomeConfiguration(ik), MastMount(s));
    world.Step(static_cast<int>(0.5 * s.physics.rate_hz));
    std::unique_ptr<Renderer> renderer;
    if (!opts->render.empty()) {
      renderer = std::make_unique<Renderer>();
      SetScenarioCameras(robot, *renderer, orchard, s);
      std::filesystem::create_directories(opts->render);
    }
    int harvested = 0;
    for (int index : targets) {
      auto snapshot = [&](const std::string& phase) {
        if (!renderer || index != targets.front()) return;
        for (const char* cam : {"overview", "wrist"}) {
          const RgbdFrame frame = robot.Capture(cam);
          WriteRgbPng((std::filesystem::path(opts->render) / (phase + "_" + cam + ".png")).string(),
                      frame.rgb);
        }
      };
      const PickResult r = OraclePick(world, robot, ik, orchard, s, index, snapshot);
      harvested += r.outcome == "harvested";
      if (opts->json) {
        std::printf("%s\n", r.ToJson().dump().c_str());
      } else {
        std::printf("fruit %-4d %-13s detached %-3s in bin %-3s fingers %d  max branch impulse "
                    "%.3f N s  %.1f s\n",
                    r.fruit_id, r.outcome.c_str(), r.detached ? "yes" : "no",
                    r.in_bin ? "yes" : "no", r.fingers_in_contact, r.max_branch_impulse,
                    r.sim_time_s);
      }
      std::fflush(stdout);
    }
    if (!opts->json) {
      std::printf("harvested %d of %zu\n", harvested, targets.size());
    }
    code = 0;
  });
}

}  // namespace pomona
