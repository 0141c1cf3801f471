// The commands as a user runs them, through the real executable: a run with frames (every
// file there, of a sensible size, each PNG well formed), --every, bench, replay mrclam on
// the shipped cut, --view3d with either camera, --camera without --view3d.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/cli.hpp"
#include "support/sanitizers.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using slamlab::testing::read_file;
using slamlab::testing::run_slamlab;

const std::string kScenarios = std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/";

class UserCommands : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = slamlab::testing::fresh_test_dir("slamlab_user_"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::uint32_t crc32(const std::string& bytes, std::size_t begin, std::size_t end) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = begin; i < end; ++i)
    c = table[(c ^ static_cast<unsigned char>(bytes[i])) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t be32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(b.at(at + i));
  return v;
}

// Why the file is not a well-formed PNG of width x height (signature, every chunk's CRC,
// IHDR first, some IDAT, IEND last), or "" when it is.
std::string png_problem(const fs::path& path, std::uint32_t width, std::uint32_t height) {
  const std::string b = read_file(path);
  if (b.compare(0, 8, "\x89PNG\r\n\x1a\n", 8) != 0) return "no PNG signature";
  std::size_t at = 8;
  bool idat = false;
  std::string last;
  while (at + 12 <= b.size()) {
    const std::uint32_t length = be32(b, at);
    if (at + 12 + length > b.size()) return "a chunk runs past the end";
    const std::string type = b.substr(at + 4, 4);
    if (crc32(b, at + 4, at + 8 + length) != be32(b, at + 8 + length)) return type + " bad CRC";
    if (at == 8) {
      if (type != "IHDR") return "IHDR is not first";
      if (be32(b, at + 8) != width || be32(b, at + 12) != height) return "size differs";
    }
    idat = idat || type == "IDAT";
    last = type;
    at += 12 + length;
  }
  if (at != b.size() || last != "IEND") return "does not end with IEND";
  return idat ? "" : "no image data";
}

std::size_t count_files(const fs::path& dir, const std::string& extension) {
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == extension) ++n;
  return n;
}

int steps_of(const fs::path& out) {
  return nlohmann::json::parse(read_file(out / "metrics.json")).at("steps").get<int>();
}

TEST_F(UserCommands, RunWithFramesWritesEveryPictureWellFormed) {
  const fs::path out = dir_ / "run";
  const auto r = run_slamlab({"run", kScenarios + "seed-slam.json", "--filters", "ekf", "--out",
                              out.string(), "--progress", "never"},
                             dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"metrics.json", "landmarks.csv", "trajectory.csv", "run.json",
                        "report.html", "figures/ekf.png", "figures/ekf.svg"}) {
    ASSERT_TRUE(fs::is_regular_file(out / f)) << f;
    EXPECT_GT(fs::file_size(out / f), 200u) << f;
  }
  // About 200 frames by default: one every round(steps / 200) steps, and the last.
  const int steps = steps_of(out);
  const int every = std::max(1, (steps + 100) / 200);
  std::size_t frames = 0;
  for (const auto& e : fs::directory_iterator(out / "frames/ekf")) {
    ++frames;
    EXPECT_EQ(png_problem(e.path(), 1280, 720), "") << e.path();
  }
  EXPECT_EQ(frames, static_cast<std::size_t>((steps - 1) / every + 1 + ((steps - 1) % every != 0)));
  EXPECT_EQ(png_problem(out / "figures/ekf.png", 1280, 720), "");
  // The report shows what was drawn.
  const std::string report = read_file(out / "report.html");
  EXPECT_NE(report.find("figures/ekf.png"), std::string::npos);
}

TEST_F(UserCommands, EverySetsTheFrameInterval) {
  const fs::path out = dir_ / "every";
  ASSERT_EQ(run_slamlab({"run", kScenarios + "seed-localization.json", "--filters", "ekf",
                         "--every", "40", "--out", out.string(), "--progress", "never"},
                        dir_)
                .status,
            0);
  const int steps = steps_of(out);
  // Steps 0, 40, 80, ... and the last.
  const std::size_t expected =
      static_cast<std::size_t>((steps - 1) / 40 + 1 + ((steps - 1) % 40 != 0));
  EXPECT_EQ(count_files(out / "frames/ekf", ".png"), expected);
}

TEST_F(UserCommands, BenchPrintsItsTimes) {
  const auto r =
      run_slamlab({"bench", "--landmarks", "30", "--visible", "5", "--steps", "40"}, dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"us_per_step", "us_per_predict", "us_per_update"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_GT(j.at(key).get<double>(), 0.0) << key;
  }
  EXPECT_LE(j.at("us_per_predict").get<double>(), j.at("us_per_step").get<double>());
  // The slow tail, and the same in covariance passes measured beside it.
  EXPECT_LE(j.at("us_per_step").get<double>(), j.at("us_per_step_p99").get<double>());
  EXPECT_LE(j.at("us_per_step_p99").get<double>(), j.at("us_per_step_max").get<double>());
  const double pass_us = j.at("us_per_covariance_pass").get<double>();
  ASSERT_GT(pass_us, 0.0);
  EXPECT_DOUBLE_EQ(j.at("passes_per_step_max").get<double>(),
                   j.at("us_per_step_max").get<double>() / pass_us);
  EXPECT_DOUBLE_EQ(j.at("passes_per_step_mean").get<double>(),
                   j.at("us_per_step_mean").get<double>() / pass_us);
  // The same by CPU time, which waits for a core on a loaded machine do not inflate.
  const double pass_cpu_us = j.at("cpu_us_per_covariance_pass").get<double>();
  ASSERT_GT(pass_cpu_us, 0.0);
  EXPECT_LE(j.at("cpu_us_per_step").get<double>(), j.at("cpu_us_per_step_p99").get<double>());
  EXPECT_LE(j.at("cpu_us_per_step_p99").get<double>(), j.at("cpu_us_per_step_max").get<double>());
  EXPECT_DOUBLE_EQ(j.at("cpu_passes_per_step_max").get<double>(),
                   j.at("cpu_us_per_step_max").get<double>() / pass_cpu_us);
  // More sightings than landmarks is a usage error.
  EXPECT_EQ(run_slamlab({"bench", "--landmarks", "3", "--visible", "5"}, dir_).status, 2);
}

TEST_F(UserCommands, ReplayMrclamCutBeatsDeadReckoning) {
  const fs::path out = dir_ / "mrclam";
  const auto r = run_slamlab({"replay", "mrclam", SLAMLAB_TEST_DATA_DIR "/mrclam_cut", "--robot",
                              "3", "--no-frames", "--out", out.string(), "--progress", "never"},
                             dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json m = nlohmann::json::parse(read_file(out / "metrics.json"));
  const nlohmann::json& f = m.at("filters");
  for (const char* name : {"ekf", "ukf", "dr"}) {
    ASSERT_TRUE(f.contains(name)) << name;
    EXPECT_EQ(f.at(name).at("status"), "ok") << name;
  }
  const double ekf = f.at("ekf").at("position_rmse_m").get<double>();
  EXPECT_GT(ekf, 0.0);
  EXPECT_LT(ekf, f.at("dr").at("position_rmse_m").get<double>());
  EXPECT_TRUE(fs::is_regular_file(out / "report.html"));
  EXPECT_TRUE(fs::is_regular_file(out / "figures/ekf.png"));
  // A robot that is not there is a usage error, and nothing is written.
  const auto bad = run_slamlab({"replay", "mrclam", SLAMLAB_TEST_DATA_DIR "/mrclam_cut", "--robot",
                                "9", "--out", (dir_ / "bad").string()},
                               dir_);
  EXPECT_EQ(bad.status, 2);
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

TEST_F(UserCommands, ReplayVictoriaCutMapsTreesAndScoresAgainstGps) {
  const fs::path out = dir_ / "victoria";
  const auto r = run_slamlab({"replay", "victoria", SLAMLAB_TEST_DATA_DIR "/victoria", "--filters",
                              "ekf", "--every", "40", "--out", out.string(), "--progress", "never"},
                             dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json m = nlohmann::json::parse(read_file(out / "metrics.json"));
  EXPECT_EQ(m.at("has_truth"), false);
  const nlohmann::json& g = m.at("filters").at("ekf").at("reference");
  // The cut's 12 s: the car drives about 12 m past trees from 5 to 70 m away.
  EXPECT_GT(g.at("landmarks_mapped").get<int>(), 0);
  EXPECT_GT(g.at("fixes_scored").get<int>(), 20);
  // GPS noise is decimetres and 12 m of odometry drift about as much: an aligned error above
  // 1.5 m means a track of the wrong shape or scale (a unicycle reading the steering angle as
  // a turn rate turns 15 times too fast).
  const double rmse = g.at("position_rmse_m").get<double>();
  EXPECT_TRUE(std::isfinite(rmse));
  EXPECT_LT(rmse, 1.5);
  EXPECT_TRUE(fs::is_regular_file(out / "report.html"));
  EXPECT_TRUE(fs::is_regular_file(out / "figures/ekf.png"));
  EXPECT_FALSE(fs::is_empty(out / "frames"));
  // A malformed line: exit 2 naming file and line, nothing written.
  const fs::path broken = dir_ / "broken";
  fs::create_directories(broken);
  for (const char* f : {"DRS.txt", "measurements.dat", "GPS.txt", "Sensors_manager.txt"})
    fs::copy_file(fs::path(SLAMLAB_TEST_DATA_DIR "/victoria") / f, broken / f);
  std::ofstream(broken / "GPS.txt", std::ios::app) << "12.5 1.0\n";
  const auto bad = run_slamlab({"replay", "victoria", broken.string(), "--out",
                                (dir_ / "bad").string(), "--progress", "never"},
                               dir_);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("GPS.txt:45"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

// --view3d through the executable: 3-D frames at the 2-D frames' steps, each a whole PNG of
// the frame size, the 3-D figure, the report's second player; --camera follow moves the
// camera, so its frames differ from the fixed camera's while the 2-D frames stay the same.
TEST_F(UserCommands, View3dDrawsTheThreeDimensionalFramesAndTheCameraMoves) {
  SLAMLAB_NORMAL_BUILD_ONLY("tests/render's View3d tests draw the same 3-D view and frames");
  const auto run = [&](const std::string& camera) {
    const fs::path out = dir_ / camera;
    const auto r = run_slamlab(
        {"run", kScenarios + "seed-slam.json", "--filters", "ekf", "--view3d", "--camera", camera,
         "--every", "200", "--no-pdf", "--out", out.string(), "--progress", "never"},
        dir_);
    EXPECT_EQ(r.status, 0) << r.err;
    return out;
  };
  const fs::path follow = run("follow");
  const int steps = steps_of(follow);
  const auto frames = static_cast<std::size_t>((steps - 1) / 200 + 1 + ((steps - 1) % 200 != 0));
  EXPECT_EQ(count_files(follow / "frames/ekf", ".png"), frames);
  EXPECT_EQ(count_files(follow / "frames3d/ekf", ".png"), frames);
  for (const auto& e : fs::directory_iterator(follow / "frames3d/ekf"))
    EXPECT_EQ(png_problem(e.path(), 1280, 720), "") << e.path();
  EXPECT_EQ(png_problem(follow / "figures/ekf_3d.png", 1280, 720), "");
  const std::string report = read_file(follow / "report.html");
  EXPECT_NE(report.find("(figures/ekf_3d.png)"), std::string::npos) << "no 3-D figure";
  std::size_t players = 0;
  for (std::size_t at = 0; (at = report.find("class=\"player\"", at)) != std::string::npos; ++at)
    ++players;
  EXPECT_EQ(players, 2u) << "the report should play the 2-D and the 3-D frames";

  const fs::path fixed = run("fixed");
  for (const char* frame : {"frame_000001.png", "frame_000003.png"}) {
    EXPECT_NE(read_file(follow / "frames3d/ekf" / frame), read_file(fixed / "frames3d/ekf" / frame))
        << frame;
    EXPECT_EQ(read_file(follow / "frames/ekf" / frame), read_file(fixed / "frames/ekf" / frame))
        << frame;
  }
}

TEST_F(UserCommands, CameraNeedsTheThreeDimensionalView) {
  const auto r = run_slamlab({"run", kScenarios + "seed-localization.json", "--camera", "follow",
                              "--no-frames", "--out", (dir_ / "cam").string()},
                             dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--view3d"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "cam"));
}

}  // namespace
