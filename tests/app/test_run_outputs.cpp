// The result files through the real executable: same seed, same bytes; Monte Carlo
// independent of --jobs; a run saved as a log and replayed gives the same estimates, those
// of a particle filter too.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "support/cli.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using slamlab::testing::read_file;
using slamlab::testing::run_slamlab;

const std::string kScenarios = std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/";

class RunOutputs : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = slamlab::testing::fresh_test_dir("slamlab_outputs_"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Columns of trajectory.csv that come from an estimator (est_*, std_*, nees) per filter.
std::map<std::string, std::vector<std::string>> estimates(const std::string& csv) {
  std::map<std::string, std::vector<std::string>> out;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const std::string filter = line.substr(0, line.find(','));
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    std::string kept;
    for (std::size_t i = 6; i < cells.size(); ++i) kept += cells[i] + ",";
    out[filter].push_back(kept);
  }
  return out;
}

TEST_F(RunOutputs, SameSeedGivesTheSameBytes) {
  for (const char* run : {"a", "b"}) {
    ASSERT_EQ(run_slamlab({"run", kScenarios + "seed-slam.json", "--no-frames", "--out",
                           (dir_ / run).string(), "--progress", "never"},
                          dir_)
                  .status,
              0);
  }
  for (const char* file : {"landmarks.csv", "trajectory.csv"}) {
    const std::string a = read_file(dir_ / "a" / file), b = read_file(dir_ / "b" / file);
    EXPECT_FALSE(a.empty()) << file;
    EXPECT_TRUE(a == b) << file << " differs between two runs with the same seed";
  }
  // metrics.json differs only in the measured runtime.
  auto drop_runtime = [](std::string text) {
    return std::regex_replace(text, std::regex("\"runtime_us_per_step\": [^,\n]*"), "");
  };
  EXPECT_EQ(drop_runtime(read_file(dir_ / "a/metrics.json")),
            drop_runtime(read_file(dir_ / "b/metrics.json")));
  // And another seed changes the estimates.
  ASSERT_EQ(run_slamlab({"run", kScenarios + "seed-slam.json", "--no-frames", "--seed", "2",
                         "--out", (dir_ / "c").string(), "--progress", "never"},
                        dir_)
                .status,
            0);
  EXPECT_TRUE(read_file(dir_ / "a/trajectory.csv") != read_file(dir_ / "c/trajectory.csv"));
}

TEST_F(RunOutputs, SeedSlamMetricsHaveEveryKeyAndSoundNumbers) {
  ASSERT_EQ(run_slamlab({"run", kScenarios + "seed-slam.json", "--no-frames", "--out",
                         (dir_ / "o").string(), "--progress", "never"},
                        dir_)
                .status,
            0);
  const auto m = nlohmann::json::parse(read_file(dir_ / "o/metrics.json"));
  EXPECT_EQ(m["scenario"], "seed-slam");
  EXPECT_EQ(m["mode"], "slam");
  for (const char* f : {"ekf", "ukf"}) {
    const auto& j = m["filters"][f];
    for (const char* key : {"status", "position_rmse_m", "heading_rmse_rad",
                            "final_position_error_m", "landmark_rmse_m", "landmarks_mapped",
                            "anees", "nees_in_95_band", "runtime_us_per_step"}) {
      EXPECT_TRUE(j.contains(key)) << f << " lacks " << key;
    }
    EXPECT_EQ(j["status"], "ok");
    EXPECT_EQ(j["landmarks_mapped"], 6);
    EXPECT_LT(j["landmark_rmse_m"].get<double>(), 0.015) << f;
    EXPECT_LT(j["position_rmse_m"].get<double>(), 0.03) << f;
  }
}

TEST_F(RunOutputs, MonteCarloDoesNotDependOnJobs) {
  for (const char* jobs : {"1", "2"}) {
    ASSERT_EQ(run_slamlab({"montecarlo", kScenarios + "seed-localization.json", "--runs", "6",
                           "--jobs", jobs, "--out", (dir_ / jobs).string(), "--progress", "never"},
                          dir_)
                  .status,
              0);
  }
  auto summary = [&](const char* jobs) {
    auto j = nlohmann::json::parse(read_file(dir_ / jobs / "montecarlo.json"));
    j.erase("command_line");
    return j.dump();
  };
  EXPECT_EQ(summary("1"), summary("2"));
  EXPECT_EQ(read_file(dir_ / "1/montecarlo_nees.csv"), read_file(dir_ / "2/montecarlo_nees.csv"));
}

TEST_F(RunOutputs, SavedLogReplaysToTheSameEstimates) {
  const std::string log = (dir_ / "run.log").string();
  ASSERT_EQ(run_slamlab({"run", kScenarios + "seed-slam.json", "--no-frames", "--save-log", log,
                         "--out", (dir_ / "sim").string(), "--progress", "never"},
                        dir_)
                .status,
            0);
  const auto replayed =
      run_slamlab({"replay", "log", log, "--mode", "slam", "--filters", "ekf,ukf", "--no-frames",
                   "--out", (dir_ / "replay").string(), "--progress", "never"},
                  dir_);
  ASSERT_EQ(replayed.status, 0) << replayed.err;
  const auto sim = estimates(read_file(dir_ / "sim/trajectory.csv"));
  const auto rep = estimates(read_file(dir_ / "replay/trajectory.csv"));
  for (const char* f : {"ekf", "ukf"}) {
    ASSERT_TRUE(sim.count(f) && rep.count(f)) << f;
    EXPECT_EQ(sim.at(f), rep.at(f)) << f;
  }
}

// The log carries the run's seed and replay runs the estimators through the same loop, so
// the particle filter draws the same numbers (seed-localization keeps the default particle
// settings, which the log does not carry).
TEST_F(RunOutputs, SavedLogReplaysAParticleFilterToTheSameEstimates) {
  const std::string log = (dir_ / "run.log").string();
  ASSERT_EQ(run_slamlab({"run", kScenarios + "seed-localization.json", "--no-frames", "--filters",
                         "pf", "--seed", "11", "--save-log", log, "--out", (dir_ / "sim").string(),
                         "--progress", "never"},
                        dir_)
                .status,
            0);
  EXPECT_NE(read_file(log).find("\nseed 11\n"), std::string::npos);
  const auto replayed =
      run_slamlab({"replay", "log", log, "--filters", "pf", "--no-dr", "--no-frames", "--out",
                   (dir_ / "replay").string(), "--progress", "never"},
                  dir_);
  ASSERT_EQ(replayed.status, 0) << replayed.err;
  const auto sim = estimates(read_file(dir_ / "sim/trajectory.csv"));
  const auto rep = estimates(read_file(dir_ / "replay/trajectory.csv"));
  ASSERT_TRUE(sim.count("pf") && rep.count("pf"));
  EXPECT_EQ(sim.at("pf"), rep.at("pf"));
}

}  // namespace
