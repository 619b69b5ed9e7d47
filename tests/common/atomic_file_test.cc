#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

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

// A killed writer's temporary is removed, a live one's (this process's) and other files are kept.
TEST_F(AtomicFileTest, StaleTemporariesOfDeadWritersAreRemoved) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // a pid no process has now
  const std::string dead = "frame.png.tmp." + std::to_string(child), live = "frame.png.tmp." + std::to_string(::getpid());
  for (const std::string& name : {dead, live, std::string("frame.png"), std::string("notes.tmp.x")}) {
    std::ofstream(dir_ / name) << "x";
  }
  EXPECT_EQ(RemoveStaleTemporaries(dir_.string()), 1);
  EXPECT_FALSE(fs::exists(dir_ / dead));
  for (const std::string& name : {live, std::string("frame.png"), std::string("notes.tmp.x")}) {
    EXPECT_TRUE(fs::exists(dir_ / name)) << name;
  }
  EXPECT_EQ(RemoveStaleTemporaries((dir_ / "missing").string()), 0);
}

}  // namespace
}  // namespace pomona
