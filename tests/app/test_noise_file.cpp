// The noise file through the executable: `fit` writes one that `replay --noise` reads and
// applies, and a bad one is refused with exit status 2, one message naming the file, the
// key and what was expected, and nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/cli.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using slamlab::testing::read_file;
using slamlab::testing::run_slamlab;

const std::string kCut = SLAMLAB_TEST_DATA_DIR "/mrclam_cut";

class NoiseFile : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = slamlab::testing::fresh_test_dir("slamlab_noise_"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(NoiseFile, FitWritesAFileThatReplayAppliesAndReports) {
  const fs::path noise = dir_ / "noise.json";
  const auto fit =
      run_slamlab({"fit", "mrclam", kCut, "--robot", "3", "--out", noise.string()}, dir_);
  ASSERT_EQ(fit.status, 0) << fit.err;
  EXPECT_NE(fit.out.find("command delay"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(read_file(noise));
  EXPECT_EQ(j["format"], "slamlab-noise 1");
  EXPECT_GT(j["range_std_m"].get<double>(), 0.0);
  const fs::path out = dir_ / "out";
  const auto replay =
      run_slamlab({"replay", "mrclam", kCut, "--robot", "3", "--noise", noise.string(),
                   "--no-frames", "--progress", "never", "--out", out.string()},
                  dir_);
  ASSERT_EQ(replay.status, 0) << replay.err;
  // The run's parameters carry the file's calibration.
  const std::string run = read_file(out / "run.json");
  EXPECT_NE(run.find("command delay (s), v scale, omega scale"), std::string::npos);
}

struct BadNoise {
  const char* name;
  std::string edit_key;  // replaced key, or "" for whole-file text
  std::string value;     // JSON text of the value; for "", the file's text
  std::string message;   // in stderr
};

TEST_F(NoiseFile, BadFilesAreRefusedNamingFileAndKey) {
  const fs::path good = dir_ / "good.json";
  ASSERT_EQ(
      run_slamlab({"fit", "mrclam", kCut, "--robot", "3", "--out", good.string()}, dir_).status, 0);
  const nlohmann::json base = nlohmann::json::parse(read_file(good));
  const std::vector<BadNoise> cases{
      {"negative", "range_std_m", "-0.1", "key 'range_std_m': expected a number > 0, found -0.1"},
      {"text", "v_scale", "\"fast\"", "key 'v_scale': expected a number > 0, found \"fast\""},
      {"gate", "gate_probability", "1.0", "key 'gate_probability': expected a number in [0, 1)"},
      {"unknown", "range_sdt_m", "0.1", "key 'range_sdt_m': unknown key"},
      {"missing", "-bearing_std_rad", "", "key 'bearing_std_rad': missing"},
      {"format", "format", "\"slamlab-noise 2\"", "key 'format': expected \"slamlab-noise 1\""},
      {"json", "", "{ \"format\": ", "not JSON"},
  };
  for (const BadNoise& c : cases) {
    const fs::path bad = dir_ / (std::string(c.name) + ".json");
    std::string text;
    if (c.edit_key.empty()) {
      text = c.value;
    } else {
      nlohmann::json j = base;
      if (c.edit_key[0] == '-') {
        j.erase(c.edit_key.substr(1));
      } else {
        j[c.edit_key] = nlohmann::json::parse(c.value);
      }
      text = j.dump(2);
    }
    std::ofstream(bad) << text;
    const fs::path out = dir_ / (std::string("out-") + c.name);
    const auto r = run_slamlab({"replay", "mrclam", kCut, "--robot", "3", "--noise", bad.string(),
                                "--no-frames", "--progress", "never", "--out", out.string()},
                               dir_);
    EXPECT_EQ(r.status, 2) << c.name;
    EXPECT_NE(r.err.find(bad.string()), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
  const auto missing = run_slamlab(
      {"replay", "mrclam", kCut, "--robot", "3", "--noise", (dir_ / "none.json").string()}, dir_);
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("none.json: cannot open the noise file"), std::string::npos);
}

}  // namespace
