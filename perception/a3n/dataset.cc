#include "perception/a3n/dataset.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/png_file.h"

namespace pomona::a3n {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read " + path.string());
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::invalid_argument(path.string() + ": not valid JSON (" + e.what() + ")");
  }
}

Eigen::Vector3d Vec(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

std::string Name(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", index);
  return buf;
}

cv::Mat ReadImage(const fs::path& path, int expected_type) {
  const std::string bytes = ReadPngBytes(path.string());
  const cv::Mat m =
      cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())), cv::IMREAD_UNCHANGED);
  if (m.empty() || m.type() != expected_type) {
    throw std::runtime_error("missing or corrupt image " + path.string());
  }
  return m;
}

}  // namespace

DatasetReader::DatasetReader(const std::string& dir) : dir_(dir) {
  const fs::path manifest = fs::path(dir) / "dataset.json";
  if (!fs::exists(manifest)) throw std::invalid_argument(dir + ": no dataset.json (not a Pomona dataset)");
  const json m = ReadJson(manifest);
  int frames = 0;
  try {
    if (!m.is_object() || m.value("format", "") != "pomona-dataset-1") {
      throw std::invalid_argument(manifest.string() + ": format is not pomona-dataset-1");
    }
    frames = m.at("frames").get<int>();
  } catch (const json::exception& e) {
    throw std::invalid_argument(manifest.string() + ": " + e.what());
  }
  if (frames < 0) throw std::invalid_argument(manifest.string() + ": frames " + std::to_string(frames) + " is negative");
  // The finished frames are those whose labels exist (an interrupted run has fewer): what is in
  // the folder is read, so a manifest's count costs nothing until its frames are there.
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(dir) / "labels", ec)) {
    const fs::path& p = entry.path();
    const std::string stem = p.stem().string();
    if (p.extension() != ".json" || stem.size() != 6 ||
        !std::all_of(stem.begin(), stem.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    const int i = std::stoi(stem);
    if (i >= frames) continue;
    const json j = ReadJson(p);
    try {
      FrameLabel& f = labels_[i];
      f.index = i;
      f.split = j.at("split").get<std::string>();
      f.condition = j.value("condition", "nominal");
      const json& c = j.at("camera");
      f.camera = c.at("name").get<std::string>();
      f.intrinsics.fx = c.at("fx").get<double>();
      f.intrinsics.fy = c.at("fy").get<double>();
      f.intrinsics.cx = c.at("cx").get<double>();
      f.intrinsics.cy = c.at("cy").get<double>();
      f.intrinsics.width = c.at("width").get<int>();
      f.intrinsics.height = c.at("height").get<int>();
      for (int r = 0; r < 4; ++r)
        for (int k = 0; k < 4; ++k) f.X_WC.matrix()(r, k) = c.at("X_WC").at(r).at(k).get<double>();
      for (const json& a : j.at("fruits")) {
        FruitLabel fl;
        fl.id = a.at("id").get<int>();
        for (int k = 0; k < 4; ++k) fl.box[static_cast<size_t>(k)] = a.at("mask_bbox").at(k).get<int>();
        fl.centre_C = Vec(a.at("centre_camera"));
        fl.approach_C = Vec(a.at("approach_camera"));
        for (int k = 0; k < 3; ++k) fl.euler[static_cast<size_t>(k)] = a.at("euler").at(k).get<double>();
        fl.distance_m = a.at("distance_m").get<double>();
        // Datasets written before the key was named for what it holds call it "occlusion".
        fl.visible_fraction = a.contains("visible_fraction") ? a.at("visible_fraction").get<double>()
                                                             : a.at("occlusion").get<double>();
        fl.visible_pixels = a.at("visible_pixels").get<int>();
        fl.grasp_clearance_m = a.value("grasp_clearance_m", -1.0);
        f.fruits.push_back(fl);
      }
    } catch (const json::exception& e) {
      throw std::invalid_argument(p.string() + ": " + e.what());
    }
  }
}

std::vector<int> DatasetReader::Frames(const std::string& split) const {
  std::vector<int> out;
  for (const auto& [index, l] : labels_) {
    if (split.empty() || l.split == split) out.push_back(index);
  }
  return out;
}

const FrameLabel& DatasetReader::Label(int index) const {
  const auto it = labels_.find(index);
  if (it == labels_.end()) {
    throw std::out_of_range("dataset " + dir_ + " has no finished frame " + std::to_string(index));
  }
  return it->second;
}

RgbdFrame DatasetReader::LoadFrame(int index, bool with_depth) const {
  const FrameLabel& l = Label(index);
  const std::string name = Name(index) + ".png";
  const fs::path root(dir_);
  cv::Mat bgr = ReadImage(root / "rgb" / name, CV_8UC3);
  const cv::Mat ids = ReadImage(root / "masks" / name, CV_16UC1);
  cv::Mat depth;
  if (with_depth) depth = ReadImage(root / "depth" / name, CV_16UC1);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  RgbdFrame f;
  f.camera = l.camera;
  f.intrinsics = l.intrinsics;
  f.X_WC = l.X_WC;
  const int w = rgb.cols, h = rgb.rows;
  if (w != l.intrinsics.width || h != l.intrinsics.height || (with_depth && depth.size() != rgb.size()) ||
      ids.size() != rgb.size()) {
    throw std::runtime_error("dataset " + dir_ + " frame " + std::to_string(index) +
                             ": image sizes disagree with its camera");
  }
  f.rgb = Image<std::uint8_t>(w, h, 3);
  std::memcpy(f.rgb.data.data(), rgb.data, f.rgb.data.size());
  f.instances = Image<std::uint16_t>(w, h);
  if (with_depth) f.depth = Image<float>(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (with_depth) f.depth.at(x, y) = depth.at<std::uint16_t>(y, x) * 0.001f;
      f.instances.at(x, y) = ids.at<std::uint16_t>(y, x);
    }
  }
  for (const FruitLabel& fl : l.fruits) {
    FruitTruth t;
    t.id = fl.id;
    t.centre_W = l.X_WC * fl.centre_C;
    t.approach_W = l.X_WC.linear() * fl.approach_C;
    f.truth.push_back(t);
  }
  return f;
}

}  // namespace pomona::a3n
