#include "sim/dataset_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/coco_rle.h"
#include "sim/image_io.h"
#include "sim/orchard_export.h"

namespace pomona {
namespace fs = std::filesystem;
namespace {

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class DatasetWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/quickstart.yaml");
    scenario_.cameras.base.width = scenario_.cameras.wrist.width = 320;
    scenario_.cameras.base.height = scenario_.cameras.wrist.height = 240;
    root_ = fs::temp_directory_path() /
            ("pomona_dataset_" +
             std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  DatasetOptions Options(const std::string& name, int frames) {
    DatasetOptions o;
    o.frames = frames;
    o.out = (root_ / name).string();
    o.frames_per_scene = 3;
    return o;
  }
  Scenario scenario_;
  fs::path root_;
};

TEST_F(DatasetWriterTest, RleMasksMatchTheMaskImagesPixelForPixel) {
  const DatasetOptions opt = Options("a", 4);
  const DatasetResult r = WriteDataset(scenario_, opt);
  EXPECT_EQ(r.frames_written, 4);
  const nlohmann::json coco = nlohmann::json::parse(Slurp(fs::path(opt.out) / "annotations.json"));
  ASSERT_EQ(coco["images"].size(), 4u);
  ASSERT_GT(coco["annotations"].size(), 4u);
  EXPECT_EQ(coco["categories"][0]["name"], "apple");
  const nlohmann::json grasps = nlohmann::json::parse(Slurp(fs::path(opt.out) / "grasps.json"));
  EXPECT_EQ(grasps["grasps"].size(), coco["annotations"].size());
  for (const auto& a : coco["annotations"]) {
    const auto& image = coco["images"][a["image_id"].get<int>() - 1];
    const Image<std::uint16_t> masks =
        ReadPng16((fs::path(opt.out) / "masks" / image["file_name"].get<std::string>()).string());
    const int h = a["segmentation"]["size"][0], w = a["segmentation"]["size"][1];
    ASSERT_EQ(w, masks.width);
    ASSERT_EQ(h, masks.height);
    const auto decoded =
        RleDecode(RleFromString(a["segmentation"]["counts"].get<std::string>()), w, h);
    int area = 0;
    const int id = a["fruit_id"];
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        ASSERT_EQ(decoded[y * w + x] != 0, masks.at(x, y) == id) << "pixel " << x << "," << y;
        area += decoded[y * w + x];
      }
    }
    EXPECT_EQ(area, a["area"].get<int>());
    EXPECT_GE(area, opt.min_visible_pixels);
  }
  for (const auto& image : coco["images"]) {
    EXPECT_TRUE(image["split"] == "train" || image["split"] == "val");
    EXPECT_TRUE(fs::exists(fs::path(opt.out) / "rgb" / image["file_name"].get<std::string>()));
    EXPECT_TRUE(fs::exists(fs::path(opt.out) / "depth" / image["file_name"].get<std::string>()));
    EXPECT_GT(image["camera"]["fx"].get<double>(), 0.0);
  }
}

TEST_F(DatasetWriterTest, ResumedRunEqualsAnUninterruptedOne) {
  const DatasetOptions full = Options("full", 5);
  WriteDataset(scenario_, full);
  DatasetOptions part = Options("part", 2);
  WriteDataset(scenario_, part);
  part.frames = 5;
  EXPECT_THROW(WriteDataset(scenario_, part), std::invalid_argument);  // without --resume
  part.resume = true;
  // What a kill -9 part-way through writing the manifest or the COCO files leaves: the resume
  // removes it with the rest of the killed run's temporaries.
  for (const char* f : {"dataset.json.tmp.4242", "annotations.json.tmp.4243", "grasps.json.tmp.4244"}) {
    std::ofstream(fs::path(part.out) / f) << "{\"cut";
  }
  const DatasetResult r = WriteDataset(scenario_, part);
  for (const char* f : {"dataset.json.tmp.4242", "annotations.json.tmp.4243", "grasps.json.tmp.4244"}) {
    EXPECT_FALSE(fs::exists(fs::path(part.out) / f)) << f;
  }
  EXPECT_EQ(r.frames_skipped, 2);
  EXPECT_EQ(r.frames_written, 3);
  for (const char* f : {"annotations.json", "grasps.json", "rgb/000004.png", "depth/000003.png",
                        "masks/000001.png"}) {
    EXPECT_EQ(Slurp(fs::path(full.out) / f), Slurp(fs::path(part.out) / f)) << f;
  }
  // A folder that holds only a temporary of a first run killed while writing its manifest is as
  // empty as before it: the dataset starts there.
  DatasetOptions first = Options("first", 1);
  fs::create_directories(first.out);
  std::ofstream(fs::path(first.out) / "dataset.json.tmp.4245") << "{";
  EXPECT_EQ(WriteDataset(scenario_, first).frames_written, 1);
  // Resuming with another seed would mix two datasets.
  Scenario other = scenario_;
  other.seed += 1;
  EXPECT_THROW(WriteDataset(other, part), std::invalid_argument);
}

TEST_F(DatasetWriterTest, SplitsAreParsedAndChecked) {
  const auto dut = ParseSplit("train:0.7,val:0.2,test:0.1");
  ASSERT_EQ(dut.size(), 3u);
  EXPECT_EQ(dut[2].first, "test");
  EXPECT_THROW(ParseSplit("train:0.7,val:0.2"), std::invalid_argument);
  EXPECT_THROW(ParseSplit("train=1"), std::invalid_argument);
  EXPECT_THROW(ParseSplit("train:x"), std::invalid_argument);
}

// Mean 8-bit luminance (Rec.601 weights, as photographs' statistics are usually given) of a frame.
double MeanLuminance(const std::string& path) {
  const Image<std::uint8_t> rgb = ReadRgbPng(path);
  double sum = 0.0;
  for (size_t p = 0; p < rgb.data.size(); p += 3) {
    sum += 0.299 * rgb.data[p] + 0.587 * rgb.data[p + 1] + 0.114 * rgb.data[p + 2];
  }
  return sum / (rgb.data.size() / 3);
}

TEST_F(DatasetWriterTest, TheFieldMixHasTheFieldPhotographsBrightness) {
  // paper_fankhauser at a quarter of the pixels (the luminance statistics do not depend on the
  // size), 48 frames of seed 2025 (the default was tuned on 2024).
  Scenario s = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/paper_fankhauser.yaml");
  s.seed = 2025;
  s.cameras.base.width = s.cameras.wrist.width = 320;
  s.cameras.base.height = s.cameras.wrist.height = 240;
  DatasetOptions o = Options("field", 48);
  o.conditions = "field";
  o.frames_per_scene = 8;
  WriteDataset(s, o);
  std::map<std::string, int> count;
  std::vector<double> field, nominal;
  for (int i = 0; i < o.frames; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d", i);
    std::ifstream in(fs::path(o.out) / "labels" / (std::string(name) + ".json"));
    const std::string condition = nlohmann::json::parse(in).at("condition");
    ++count[condition];
    (condition == "nominal" ? nominal : field)
        .push_back(MeanLuminance((fs::path(o.out) / "rgb" / (std::string(name) + ".png")).string()));
  }
  EXPECT_GE(count.size(), 5u);  // of the six, in 48 frames
  for (const auto& entry : count) {
    const std::string& name = entry.first;
    EXPECT_TRUE(std::any_of(FieldMix().begin(), FieldMix().end(), [&](const auto& c) { return c.first == name; }))
        << name;
  }
  std::vector<double> all = field;
  all.insert(all.end(), nominal.begin(), nominal.end());
  std::sort(all.begin(), all.end());
  // The bounds for the mix: the median between 35 and 90, the frames spanning at least
  // 15 (dusk) to 170 (a nominal frame's sunlit canopy under a pale sky); measured 2026-12-23.
  const double median = 0.5 * (all[all.size() / 2 - 1] + all[all.size() / 2]);
  EXPECT_GT(median, 35.0);
  EXPECT_LT(median, 90.0);
  EXPECT_LT(all.front(), 30.0);
  EXPECT_GT(all.back(), 150.0);
  const nlohmann::json coco = nlohmann::json::parse(Slurp(fs::path(o.out) / "annotations.json"));
  EXPECT_TRUE(coco["images"][0].contains("condition"));
  EXPECT_EQ(nlohmann::json::parse(Slurp(fs::path(o.out) / "dataset.json"))["conditions"], "field");
}

TEST_F(DatasetWriterTest, AFieldMixDrawsEachScenesCanopyAndKeepsItsWoodAndFruit) {
  const Scenario s = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/paper_fankhauser.yaml");
  int denser = 0;
  double most = 0.0;
  for (int scene = 0; scene < 10; ++scene) {
    const Orchard plain = DatasetOrchard(s, scene), field = DatasetOrchard(s, scene, "field");
    ASSERT_EQ(field.fruits.size(), plain.fruits.size());
    for (size_t i = 0; i < plain.fruits.size(); ++i) ASSERT_EQ(field.fruits[i].centre, plain.fruits[i].centre);
    EXPECT_EQ(field.branches.size(), plain.branches.size());
    const double ratio = static_cast<double>(field.leaves.size()) / plain.leaves.size();
    // 1 - 2.5 times the leaves (a few per cent fewer where rosettes crowd the fruit).
    EXPECT_GT(ratio, 0.9) << scene;
    EXPECT_LT(ratio, 2.6) << scene;
    denser += ratio > 1.2;
    most = std::max(most, ratio);
    EXPECT_EQ(OrchardToJson(field).dump(), OrchardToJson(DatasetOrchard(s, scene, "field")).dump());
  }
  EXPECT_GE(denser, 5);  // of ten scenes, for U(1, 2.5)
  EXPECT_GT(most, 1.8);
}

TEST_F(DatasetWriterTest, OneConditionForEveryFrameAndUnknownOnesRefused) {
  DatasetOptions o = Options("dusk", 3);
  o.conditions = "dusk";
  WriteDataset(scenario_, o);
  const nlohmann::json coco = nlohmann::json::parse(Slurp(fs::path(o.out) / "annotations.json"));
  for (const auto& image : coco["images"]) {
    EXPECT_EQ(image["condition"], "dusk");
    // A thousandth of daylight at the sensor's longest exposure and highest gain.
    EXPECT_LT(MeanLuminance((fs::path(o.out) / "rgb" / image["file_name"].get<std::string>()).string()), 40.0);
  }
  DatasetOptions bad = Options("bad", 1);
  bad.conditions = "night";
  EXPECT_THROW(WriteDataset(scenario_, bad), std::invalid_argument);
  EXPECT_FALSE(fs::exists(bad.out));
}

}  // namespace
}  // namespace pomona
