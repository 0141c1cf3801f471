// Every input a fuzz target once crashed on, replayed through the same checks as the target
// (fuzz/checks.hpp): tests/data/fuzz_regressions/<target>/<case>. Each must now be accepted
// or refused with the reader's documented error naming the file; any other exception fails
// the test and a crash kills it. Also: the shipped inputs the seed corpora come from pass
// the targets' checks, so a target's oracle is known to hold on good data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/checks.hpp"

namespace slamlab::fuzz {
namespace {

namespace fs = std::filesystem;

const fs::path kRegressions = fs::path(SLAMLAB_TEST_DATA_DIR) / "fuzz_regressions";

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Outcome check(const std::string& target, const std::string& input, const std::string& scratch) {
  if (target == "scenario") return check_scenario(input);
  if (target == "run_record") return check_run_record(input);
  if (target == "slamlab_log") return check_slamlab_log(input, scratch);
  if (target == "mrclam") return check_mrclam(input, scratch);
  throw std::invalid_argument("no fuzz target '" + target + "'");
}

std::vector<fs::path> regression_cases() {
  std::vector<fs::path> cases;
  if (!fs::is_directory(kRegressions)) return cases;
  for (const auto& target : fs::directory_iterator(kRegressions)) {
    if (!target.is_directory()) continue;
    for (const auto& c : fs::directory_iterator(target.path())) cases.push_back(c.path());
  }
  std::sort(cases.begin(), cases.end());
  return cases;
}

class FuzzRegression : public ::testing::TestWithParam<fs::path> {};

TEST_P(FuzzRegression, HandledCleanly) {
  const fs::path& path = GetParam();
  const ScratchDir scratch;
  const std::string target = path.parent_path().filename().string();
  const Outcome outcome = check(target, read_file(path), scratch.path());
  if (!outcome.accepted) {
    EXPECT_FALSE(outcome.refusal.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(Saved, FuzzRegression, ::testing::ValuesIn(regression_cases()),
                         [](const ::testing::TestParamInfo<fs::path>& info) {
                           std::string name = info.param.parent_path().filename().string() + "_" +
                                              info.param.stem().string();
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

TEST(FuzzChecks, ShippedScenariosAccepted) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(SLAMLAB_SOURCE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".json") continue;
    ++count;
    const Outcome outcome = check_scenario(read_file(entry.path()));
    EXPECT_TRUE(outcome.accepted) << entry.path() << ": " << outcome.refusal;
  }
  EXPECT_GT(count, 0);
}

TEST(FuzzChecks, GoldenLogRoundTripsAndReplays) {
  const ScratchDir scratch;
  const Outcome outcome = check_slamlab_log(
      read_file(fs::path(SLAMLAB_TEST_DATA_DIR) / "golden" / "seed-slam.log"), scratch.path());
  EXPECT_TRUE(outcome.accepted) << outcome.refusal;
}

TEST(FuzzChecks, MrclamCutAsOneBundleIsRead) {
  const fs::path cut = fs::path(SLAMLAB_TEST_DATA_DIR) / "mrclam_cut";
  std::string bundle;
  for (const char* file : {"Barcodes.dat", "Landmark_Groundtruth.dat", "Robot3_Odometry.dat",
                           "Robot3_Measurement.dat", "Robot3_Groundtruth.dat"}) {
    bundle += read_file(cut / file) + kMrclamBundleSeparator;
  }
  const auto files = split_mrclam_bundle(bundle);
  ASSERT_EQ(files.size(), 5u);
  EXPECT_EQ(files[2].first, "Robot1_Odometry.dat");
  EXPECT_EQ(files[2].second, read_file(cut / "Robot3_Odometry.dat"));
  const ScratchDir scratch;
  const Outcome outcome = check_mrclam(bundle, scratch.path());
  EXPECT_TRUE(outcome.accepted) << outcome.refusal;
}

TEST(FuzzChecks, BundleCutShortLeavesFilesMissing) {
  const ScratchDir scratch;
  const Outcome outcome = check_mrclam("1 5\f", scratch.path());
  EXPECT_FALSE(outcome.accepted);
  EXPECT_NE(outcome.refusal.find("Landmark_Groundtruth.dat"), std::string::npos) << outcome.refusal;
}

TEST(FuzzChecks, RefusalsNameTheFile) {
  const Outcome record = check_run_record("{\"format\": 1}");
  EXPECT_FALSE(record.accepted);
  EXPECT_EQ(record.refusal.rfind("run.json: ", 0), 0u) << record.refusal;
  const Outcome scenario = check_scenario("{\"dt\": \"fast\"}");
  EXPECT_FALSE(scenario.accepted);
  EXPECT_EQ(scenario.refusal.rfind("fuzz.json: ", 0), 0u) << scenario.refusal;
}

}  // namespace
}  // namespace slamlab::fuzz
