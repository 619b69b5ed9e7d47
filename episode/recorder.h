#pragma once

// `pomona run --record`: an overview video of each episode with the planned tool path drawn, the
// overview at the start of each pick and the wrist camera's view at its fruit, the base views.
// Files are named episode_<e><what>.<ext> in the folder.

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "planning/ur5_ik.h"
#include "sim/sim_robot.h"

namespace pomona {

class Recorder {
 public:
  // Creates `dir`. The robot's cameras must be set (SetScenarioCameras).
  Recorder(const std::string& dir, int episode, SimRobot& robot, const Ur5Ik& ik, const Eigen::Isometry3d& X_WB);
  // An episode that ended without Finish (it threw) leaves no partial video.
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // One video frame: the overview camera's view with the path drawn, into a temporary video
  // beside the final one. Throws std::runtime_error when the video cannot be written.
  void Frame();
  // Closes the video, reads it back and moves it into place. Throws std::runtime_error naming
  // it when it does not hold every frame (a full disk), removing the temporary.
  void Finish();
  // The overview with the path as a PNG at the start of pick `pick`; the wrist camera's at the
  // fruit.
  void PickStart(int pick);
  void Grasping(int pick);
  // The tool path to draw (joint waypoints).
  void Path(const std::vector<Vector6d>& path) { path_ = path; }
  // A camera's view as a PNG named episode_<e><what>.png.
  void Still(const std::string& camera, const std::string& what);
  std::string Name(const std::string& what, const std::string& ext) const;

 private:
  cv::Mat Overview();  // BGR
  static std::string PickName(int pick);

  std::string dir_;
  int episode_;
  SimRobot& robot_;
  const Ur5Ik& ik_;
  Eigen::Isometry3d X_WB_;
  cv::VideoWriter video_;
  int frames_ = 0;
  std::vector<Vector6d> path_;
};

}  // namespace pomona
