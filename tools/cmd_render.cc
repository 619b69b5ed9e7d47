#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common/atomic_file.h"
#include "sim/camera_rig.h"
#include "sim/d435_noise.h"
#include "sim/image_io.h"
#include "sim/labels.h"
#include "sim/orchard_generator.h"
#include "sim/renderer.h"
#include "tools/commands.h"
#include "tools/memory_check.h"
#include "tools/scenario_args.h"

namespace pomona {
namespace {

Eigen::Vector3d ParseXyz(const std::string& flag, const std::string& text) {
  std::stringstream ss(text);
  Eigen::Vector3d v;
  char comma;
  if (!(ss >> v.x() >> comma >> v.y() >> comma >> v.z()) || !ss.eof()) {
    throw std::invalid_argument(flag + " " + text + ": expected x,y,z in metres");
  }
  return v;
}

struct RenderOptions {
  ScenarioArgs scenario;
  std::string camera = "base";
  std::string pose, look_at, noise = "on", out;
  int fruit = 0;
  double distance = 0.4;
};

}  // namespace

void AddRenderCommand(CLI::App& app, int& code) {
  auto opts = std::make_shared<RenderOptions>();
  CLI::App* sub = app.add_subcommand(
      "render", "Render one RGB-D frame with D435 noise and ground-truth labels");
  opts->scenario.AddTo(*sub);
  sub->add_option("--camera", opts->camera, "base (on the robot base) or wrist (a local view)")
      ->check(CLI::IsMember({"base", "wrist"}));
  sub->add_option("--pose", opts->pose, "camera position in the world, overriding the mount")
      ->type_name("X,Y,Z");
  sub->add_option("--look-at", opts->look_at, "point the camera looks at (with --pose)")
      ->type_name("X,Y,Z");
  sub->add_option("--fruit", opts->fruit,
                  "wrist camera: fruit id to look at (default: the one nearest the arm)");
  sub->add_option("--distance", opts->distance, "wrist camera: distance to that fruit, m")
      ->check(CLI::Range(0.1, 3.0));
  sub->add_option("--noise", opts->noise, "D435 depth noise")->check(CLI::IsMember({"on", "off"}));
  sub->add_option("--out", opts->out, "output folder")->required();
  sub->callback([opts, &code] {
    Scenario s = opts->scenario.Load();
    s.sensor.noise = opts->noise == "on";
    CheckMemory(s, opts->scenario.path);
    if (!opts->look_at.empty() && opts->pose.empty()) {
      throw std::invalid_argument("--look-at needs --pose");
    }
    const Orchard orchard = GenerateOrchard(s.orchard, s.seed);
    const CameraConfig& cam = opts->camera == "base" ? s.cameras.base : s.cameras.wrist;
    const CameraIntrinsics k = IntrinsicsOf(cam);
    Eigen::Isometry3d X_WC;
    if (!opts->pose.empty()) {
      const Eigen::Vector3d eye = ParseXyz("--pose", opts->pose);
      const Eigen::Vector3d target =
          opts->look_at.empty() ? eye + Eigen::Vector3d::UnitY() : ParseXyz("--look-at", opts->look_at);
      X_WC = LookAt(eye, target);
    } else if (opts->camera == "base") {
      X_WC = BaseCameraPose(s);
    } else {
      if (orchard.fruits.empty()) throw std::invalid_argument("the orchard has no fruit to look at");
      int index = -1;
      if (opts->fruit > 0) {
        if (opts->fruit > static_cast<int>(orchard.fruits.size())) {
          throw std::invalid_argument("--fruit " + std::to_string(opts->fruit) + ": the orchard has " +
                                      std::to_string(orchard.fruits.size()) + " fruit");
        }
        index = opts->fruit - 1;
      } else {
        double best = 1e9;
        for (size_t i = 0; i < orchard.fruits.size(); ++i) {
          const double d = (orchard.fruits[i].centre - ArmShoulder(s)).norm();
          if (d < best) best = d, index = static_cast<int>(i);
        }
      }
      X_WC = WristViewPose(s, orchard.fruits[index].centre, opts->distance);
    }
    Renderer renderer;
    renderer.SetScene(orchard);
    SetScenarioLook(renderer, s, orchard);
    const auto t0 = std::chrono::steady_clock::now();
    const RgbdFrame frame = renderer.Render(k, X_WC, opts->camera);
    const double render_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    Rng noise_rng(s.seed, "sensor_noise");
    const Image<float> depth = ApplyD435Noise(frame, s.sensor, noise_rng);
    const std::vector<FruitLabel> labels = LabelFrame(frame, orchard);

    const std::filesystem::path dir(opts->out);
    std::filesystem::create_directories(dir);
    WriteRgbPng((dir / "rgb.png").string(), frame.rgb);
    WriteDepthPng((dir / "depth.png").string(), depth);
    WritePng16((dir / "instances.png").string(), frame.instances);
    WriteRgbPng((dir / "overlay.png").string(), MakeOverlay(frame, depth));
    WriteRgbPng((dir / "triptych.png").string(), MakeTriptych(frame, depth));
    nlohmann::json j = {{"camera", CameraToJson(frame)},
                        {"fruits", nlohmann::json::array()},
                        {"instance_classes",
                         {{"sky", instance::kSky}, {"fruit", "1 - 59999 (fruit id)"},
                          {"wood", instance::kWood}, {"leaf", instance::kLeaf},
                          {"trellis", instance::kTrellis}, {"ground", instance::kGround},
                          {"robot", instance::kRobot}}},
                        {"depth_unit_m", 0.001}};
    for (const FruitLabel& l : labels) j["fruits"].push_back(ToJson(l));
    WriteFileAtomic((dir / "labels.json").string(), j.dump(1) + "\n");
    std::printf("rendered %s camera %dx%d on %s in %.1f ms: %zu fruit in view\n",
                opts->camera.c_str(), k.width, k.height, renderer.gl_renderer().c_str(), render_ms,
                labels.size());
    std::printf("wrote    %s/{rgb,depth,instances,overlay,triptych}.png, labels.json\n",
                opts->out.c_str());
    code = 0;
  });
}

}  // namespace pomona
