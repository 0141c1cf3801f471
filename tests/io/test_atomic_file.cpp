// Output files appear whole or not at all, and a failed write leaves nothing behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "io/atomic_file.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = slamlab::testing::fresh_test_dir("slamlab_io_"); }
  void TearDown() override { fs::remove_all(dir_); }
  int entries(const fs::path& dir) const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::recursive_directory_iterator(dir)) ++n;
    return n;
  }
  fs::path dir_;
};

TEST_F(AtomicFile, WritesTheBytesAndCreatesTheFolder) {
  const fs::path path = dir_ / "a" / "b" / "out.bin";
  const std::string bytes("x\0y\n", 4);
  std::string error;
  ASSERT_TRUE(slamlab::write_file_atomically(path.string(), bytes, &error)) << error;
  EXPECT_EQ(read_file(path), bytes);
  EXPECT_EQ(entries(dir_ / "a" / "b"), 1) << "a temporary was left beside the file";
}

TEST_F(AtomicFile, ReplacesAnOlderFileWhole) {
  const fs::path path = dir_ / "metrics.json";
  slamlab::write_file_atomically(path.string(), std::string(10000, 'a'));
  slamlab::write_file_atomically(path.string(), "short");
  EXPECT_EQ(read_file(path), "short");
  EXPECT_EQ(entries(dir_), 1);
}

TEST_F(AtomicFile, FailureNamesThePathAndLeavesNothing) {
  // A folder where the file should go: the rename cannot replace it.
  const fs::path path = dir_ / "report.html";
  fs::create_directories(path / "inside");
  std::string error;
  EXPECT_FALSE(slamlab::write_file_atomically(path.string(), "text", &error));
  EXPECT_NE(error.find(path.string()), std::string::npos) << error;
  EXPECT_EQ(entries(dir_), 2) << "the temporary survived the failed rename";
  EXPECT_THROW(slamlab::write_file_atomically(path.string(), "text"), std::runtime_error);
}

TEST_F(AtomicFile, FolderThatCannotBeMadeIsReported) {
  const fs::path blocker = dir_ / "plain_file";
  slamlab::write_file_atomically(blocker.string(), "not a folder");
  std::string error;
  EXPECT_FALSE(slamlab::write_file_atomically((blocker / "out.csv").string(), "x", &error));
  EXPECT_NE(error.find("out.csv"), std::string::npos) << error;
}

TEST(TemporaryPath, IsBesideTheFileAndNamesTheProcess) {
  const std::string t = slamlab::temporary_path_for("/x/y/frame.png");
  EXPECT_EQ(t.rfind("/x/y/frame.png.tmp", 0), 0u) << t;
  EXPECT_EQ(t, "/x/y/frame.png.tmp" + std::to_string(::getpid()));
}

}  // namespace
