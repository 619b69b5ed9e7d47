#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/atomic_file.h"

namespace pomona {
namespace fs = std::filesystem;
namespace {

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pomona_atomic_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesAndReplacesWithoutLeftovers) {
  const fs::path p = dir_ / "a.json";
  WriteFileAtomic(p.string(), "first");
  WriteFileAtomic(p.string(), "second");
  EXPECT_EQ(Read(p), "second");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(AtomicFileTest, MissingFolderThrowsAndWritesNothing) {
  EXPECT_THROW(WriteFileAtomic((dir_ / "no" / "a.json").string(), "x"), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}

TEST_F(AtomicFileTest, FailedMultiFileWriteKeepsTheOldFile) {
  const fs::path p = dir_ / "m.obj";
  WriteFileAtomic(p.string(), "old");
  EXPECT_THROW(WriteFilesAtomic(p.string(),
                                [](const std::string& d, const std::string& name) {
                                  std::ofstream(d + "/" + name) << "half";
                                  throw std::runtime_error("exporter failed");
                                }),
               std::runtime_error);
  EXPECT_EQ(Read(p), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(AtomicFileTest, MultiFileWriteMovesSideFiles) {
  const fs::path p = dir_ / "m.obj";
  WriteFilesAtomic(p.string(), [](const std::string& d, const std::string& name) {
    std::ofstream(d + "/" + name) << "main";
    std::ofstream(d + "/m.mtl") << "side";
  });
  EXPECT_EQ(Read(p), "main");
  EXPECT_EQ(Read(dir_ / "m.mtl"), "side");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 2);
}

// A killed writer's temporaries go; the folder's other files, ".tmp." in a name without a pid
// after it included, stay.
TEST_F(AtomicFileTest, TemporariesOfAKilledWriterAreRemoved) {
  const std::vector<std::string> temporaries = {"frame.png.tmp.4242", "labels.json.tmp.17"};
  const std::vector<std::string> kept = {"frame.png", "notes.tmp.x", "a.tmp."};
  for (const auto* names : {&temporaries, &kept}) {
    for (const std::string& name : *names) std::ofstream(dir_ / name) << "x";
  }
  EXPECT_EQ(RemoveTemporaries(dir_.string()), 2);
  for (const std::string& name : temporaries) EXPECT_FALSE(fs::exists(dir_ / name)) << name;
  for (const std::string& name : kept) EXPECT_TRUE(fs::exists(dir_ / name)) << name;
  EXPECT_EQ(RemoveTemporaries((dir_ / "missing").string()), 0);
  // Only those of the files named with a prefix, when one is given.
  for (const char* name : {"rpn.losses.png.tmp.9", "grasp.losses.png.tmp.9"}) std::ofstream(dir_ / name) << "x";
  EXPECT_EQ(RemoveTemporaries(dir_.string(), "rpn."), 1);
  EXPECT_TRUE(fs::exists(dir_ / "grasp.losses.png.tmp.9"));
}

}  // namespace
}  // namespace pomona
