#include "episode/recorder.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "sim/image_io.h"

namespace pomona {

Recorder::Recorder(const std::string& dir, int episode, SimRobot& robot, const Ur5Ik& ik, const Eigen::Isometry3d& X_WB)
    : dir_(dir), episode_(episode), robot_(robot), ik_(ik), X_WB_(X_WB) {
  std::filesystem::create_directories(dir_);
}

Recorder::~Recorder() {
  if (!video_.isOpened()) return;
  video_.release();
  std::error_code ec;
  std::filesystem::remove(Name(".tmp", ".mp4"), ec);
}

cv::Mat Recorder::Overview() {
  const RgbdFrame f = robot_.Capture("overview");
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(f.rgb.height, f.rgb.width, CV_8UC3, const_cast<std::uint8_t*>(f.rgb.data.data())), bgr,
               cv::COLOR_RGB2BGR);
  const Eigen::Isometry3d X_CW = f.X_WC.inverse();
  std::vector<cv::Point> line;
  for (const Vector6d& q : path_) {
    const Eigen::Vector3d p_C = X_CW * (X_WB_ * ik_.Forward(q).translation());
    if (p_C.z() <= 0.05) continue;
    const Eigen::Vector2d uv = f.intrinsics.Project(p_C);
    line.emplace_back(static_cast<int>(uv.x()), static_cast<int>(uv.y()));
  }
  if (line.size() > 1) cv::polylines(bgr, line, false, cv::Scalar(40, 220, 255), 2, cv::LINE_AA);
  return bgr;
}

void Recorder::Frame() {
  const cv::Mat bgr = Overview();
  if (!video_.isOpened()) {
    const std::string path = Name("", ".mp4");
    video_.open(Name(".tmp", ".mp4"), cv::VideoWriter::fourcc('a', 'v', 'c', '1'), 10.0, bgr.size());
    if (!video_.isOpened()) throw std::runtime_error("--record: cannot write the video " + path);
  }
  video_.write(bgr);
  ++frames_;
}

void Recorder::Finish() {
  if (!video_.isOpened()) return;
  video_.release();
  const std::string tmp = Name(".tmp", ".mp4"), path = Name("", ".mp4");
  // The encoder does not report a failed write: the frames on disk tell.
  cv::VideoCapture back(tmp);
  const int on_disk = back.isOpened() ? static_cast<int>(back.get(cv::CAP_PROP_FRAME_COUNT)) : 0;
  back.release();
  std::error_code ec;
  if (on_disk != frames_) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("--record: cannot write the video " + path + ": " + std::to_string(on_disk) + " of " +
                             std::to_string(frames_) + " frames on disk (is the disk full?)");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("--record: cannot move the video into " + path + ": " + ec.message());
}

void Recorder::PickStart(int pick) {
  cv::Mat rgb;
  cv::cvtColor(Overview(), rgb, cv::COLOR_BGR2RGB);
  Image<std::uint8_t> image(rgb.cols, rgb.rows, 3);
  std::copy(rgb.data, rgb.data + image.data.size(), image.data.begin());
  WriteRgbPng(Name(PickName(pick) + "_overview", ".png"), image);
}

void Recorder::Grasping(int pick) { Still("wrist", PickName(pick) + "_wrist"); }

std::string Recorder::PickName(int pick) {
  char what[32];
  std::snprintf(what, sizeof(what), "_pick_%02d", pick);
  return what;
}

void Recorder::Still(const std::string& camera, const std::string& what) {
  WriteRgbPng(Name(what, ".png"), robot_.Capture(camera).rgb);
}

std::string Recorder::Name(const std::string& what, const std::string& ext) const {
  return (std::filesystem::path(dir_) / ("episode_" + std::to_string(episode_) + what + ext)).string();
}

}  // namespace pomona
