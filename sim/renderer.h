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
#include "sim/orchard.h"

namespace pomona {

struct Lighting {
  // Direction the sunlight travels, world frame (normalised on use): from behind the robot, high.
  Eigen::Vector3d sun_direction = Eigen::Vector3d(0.25, 0.55, -0.8);
  double sun_intensity = 0.85;
  double ambient = 0.4;
  double exposure = 1.0;  // multiplies the linear colour before sRGB encoding
  Eigen::Vector3f sky_colour = Eigen::Vector3f(0.62f, 0.76f, 0.92f);
  Eigen::Vector3f colour_gain = Eigen::Vector3f::Ones();  // per channel, white balance
  bool shadows = true;
};

// Lighting from the scenario's render section. With `jitter` (and config.randomise) the sun's
// direction and strength, the ambient light, the exposure and the colour balance are drawn at
// random around the configured values (domain randomisation).
Lighting MakeLighting(const RenderConfig& config, Rng* jitter = nullptr);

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
  // Draws a robot from its links' visual shapes (boxes, cylinders, spheres, meshes through
  // assimp), labelled instance::kRobot. It receives shadows but casts none (the shadow map stays
  // cached while the arm moves). Throws std::runtime_error for a mesh assimp cannot read.
  void SetRobot(const RobotModel& model);
  // World poses of the robot's links by name; links without a pose are not drawn.
  void SetRobotPose(const std::map<std::string, Eigen::Isometry3d>& X_WL);

  // Renders the scene from a camera with optical frame X_WC. Throws std::logic_error before
  // SetScene.
  RgbdFrame Render(const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_WC,
                   const std::string& camera_name = "camera");

  // "llvmpipe (LLVM ...)" or the GPU's name.
  std::string gl_renderer() const;
  size_t triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pomona
