#pragma once

// Off-screen OpenGL 3.3 core rendering through EGL: no window, no X server, no GPU needed (Mesa's
// llvmpipe on the surfaceless platform); a hardware EGL device is preferred where one exists.
// One pass gives aligned colour (8-bit sRGB), metric depth along the optical axis and instance ids
// (fruit ids, other parts as classes; see common/rgbd_frame.h). A sun with a shadow map plus
// ambient light; leaves are lit on both sides, their undersides paler.

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/rgbd_frame.h"
#include "common/robot_model.h"
#include "common/rng.h"
#include "common/scenario.h"
#include "sim/backdrop.h"
#include "sim/colour_camera.h"
#include "sim/orchard.h"

namespace pomona {

enum class SkyModel { kFlat, kClear, kOvercast };

struct Lighting {
  // Direction the sunlight travels, world frame (normalised on use): from behind the robot, high.
  Eigen::Vector3d sun_direction = Eigen::Vector3d(0.25, 0.55, -0.8);
  double sun_intensity = 0.85;
  Eigen::Vector3f sun_colour = Eigen::Vector3f::Ones();  // tint of the sunlight (warm when low)
  double ambient = 0.4;
  double exposure = 1.0;  // multiplies the linear colour before sRGB encoding
  // kFlat: one colour. kClear, kOvercast: the CIE standard general sky's clear (type 12) and
  // overcast (type 1) luminance distributions around the sun, sky_luminance at the zenith in the
  // units in which a white surface facing the sun returns sun_intensity + ambient.
  SkyModel sky = SkyModel::kFlat;
  Eigen::Vector3f sky_colour = Eigen::Vector3f(0.62f, 0.76f, 0.92f);
  double sky_luminance = 0.2;
  Eigen::Vector3f colour_gain = Eigen::Vector3f::Ones();  // per channel, white balance
  bool shadows = true;
  // The field scene: the backdrop drawn (SetBackdrop), the ambient light occluded by the
  // canopies, apples of varied shape and skin, the ground's cover.
  bool field_scene = false;
  bool ambient_occlusion = true;  // with field_scene
  enum class Ground { kGrass, kSoil, kMulch, kMown } ground = Ground::kGrass;
};

// Lighting from the scenario's render section. With `jitter` (and config.randomise) the sun's
// direction and strength, the ambient light, the exposure and the colour balance are drawn at
// random around the configured values (domain randomisation); a preset's are drawn within the
// condition's ranges (docs/cameras.md); with `sun` as well, the sun's position is drawn from it
// instead (a dataset draws it once per scene, so that a scene's frames share one shadow map).
// Throws std::invalid_argument for an unknown preset.
Lighting MakeLighting(const RenderConfig& config, Rng* jitter = nullptr, Rng* sun = nullptr);

class Renderer {
 public:
  // Creates the EGL display and context. Throws std::runtime_error naming the failing step when
  // no EGL display or OpenGL 3.3 context can be had.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads the orchard's static geometry and its fruit (at their rest poses).
  void SetScene(const Orchard& orchard);
  // Moves the fruit: X_WF[i] is fruit i's pose (index into Orchard::fruits); `hidden[i]` (if
  // given) removes it from the images, e.g. once harvested. Throws std::invalid_argument on a
  // size mismatch.
  void SetFruitPoses(const std::vector<Eigen::Isometry3d>& X_WF,
                     const std::vector<bool>& hidden = {});
  void SetLighting(const Lighting& lighting);
  // The colour sensor that exposes every following Render's linear light when config.enabled
  // (off: the render's own sRGB at Lighting::exposure). `seed` seeds its noise, each Render after
  // this call drawing the next stream; `motion` is the camera's during each exposure.
  void SetColourSensor(const ColourSensorConfig& config, std::uint64_t seed, const CameraMotion& motion = {});
  // What the field scene draws around the section (shown while Lighting::field_scene is on);
  // replaced by the next call, cleared by SetScene.
  void SetBackdrop(const Backdrop& backdrop);
  // Draws a robot from its links' visual shapes (boxes, cylinders, spheres, meshes through
  // assimp), labelled instance::kRobot. It receives shadows but casts none (the shadow map stays
  // cached while the arm moves). Throws std::runtime_error for a mesh assimp cannot read.
  void SetRobot(const RobotModel& model);
  // World poses of the robot's links by name; links without a pose are not drawn.
  void SetRobotPose(const std::map<std::string, Eigen::Isometry3d>& X_WL);

  // Renders the scene from a camera with optical frame X_WC. Throws std::logic_error before
  // SetScene. With `linear`, the colour is the scene's linear light instead (exposure and gain
  // applied, not clipped; 3 channels), for a camera model to expose (sim/colour_camera.h), and
  // frame.rgb is left empty.
  RgbdFrame Render(const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_WC,
                   const std::string& camera_name = "camera", Image<float>* linear = nullptr);

  // "llvmpipe (LLVM ...)" or the GPU's name.
  std::string gl_renderer() const;
  size_t triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The scenario's look on a renderer that holds `orchard` (after SetScene): its lighting, the
// field scene's backdrop (render.field_scene) and the colour sensor (cameras.colour), both
// seeded by the orchard's seed.
void SetScenarioLook(Renderer& renderer, const Scenario& scenario, const Orchard& orchard);

}  // namespace pomona
