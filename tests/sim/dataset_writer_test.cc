#include "sim/dataset_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/coco_rle.h"
#include "sim/image_io.h"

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
  const DatasetResult r = WriteDataset(scenario_, part);
  EXPECT_EQ(r.frames_skipped, 2);
  EXPECT_EQ(r.frames_written, 3);
  for (const char* f : {"annotations.json", "grasps.json", "rgb/000004.png", "depth/000003.png",
                        "masks/000001.png"}) {
    EXPECT_EQ(Slurp(fs::path(full.out) / f), Slurp(fs::path(part.out) / f)) << f;
  }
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

}  // namespace
}  // namespace pomona
