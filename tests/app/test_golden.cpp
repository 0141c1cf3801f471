// What users see must not change when the code is rearranged: every case of
// tests/data/golden/cases.txt (the shipped scenarios, every estimator, the MRCLAM cut and a
// saved log) run through the executable gives the same bytes in landmarks.csv and
// trajectory.csv and the same metrics.json, the measured runtime aside, as the reference
// results written by scripts/make_golden.sh.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/sanitizers.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using slamlab::testing::read_file;
using slamlab::testing::run_slamlab;

const fs::path kGolden = fs::path(SLAMLAB_TEST_DATA_DIR) / "golden";

struct GoldenCase {
  std::string name;
  std::vector<std::string> args;
};

// Named in test output by its case name, not its bytes.
void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.name; }

std::string substitute(std::string text) {
  const std::pair<std::string, std::string> keys[] = {{"{src}", SLAMLAB_SOURCE_DIR},
                                                      {"{golden}", kGolden.string()}};
  for (const auto& [key, value] : keys) {
    for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at)) {
      text.replace(at, key.size(), value);
      at += value.size();
    }
  }
  return text;
}

std::vector<GoldenCase> read_cases() {
  std::vector<GoldenCase> cases;
  std::ifstream in(kGolden / "cases.txt");
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    GoldenCase c;
    words >> c.name;
    for (std::string word; words >> word;) c.args.push_back(substitute(word));
    cases.push_back(c);
  }
  return cases;
}

// The measured runtime is the only value that may differ between equal runs.
nlohmann::json without_runtime(nlohmann::json value) {
  if (value.is_object()) {
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (it.key() == "runtime_us_per_step") {
        it.value() = nullptr;
      } else {
        it.value() = without_runtime(it.value());
      }
    }
  } else if (value.is_array()) {
    for (auto& item : value) item = without_runtime(item);
  }
  return value;
}

// The first line where two texts differ, for a message a reader can act on.
std::string first_difference(const std::string& expected, const std::string& actual) {
  std::istringstream a(expected), b(actual);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(a, la));
    const bool more_b = static_cast<bool>(std::getline(b, lb));
    if (!more_a && !more_b) return "identical lines (line endings differ)";
    if (la != lb || more_a != more_b) {
      return "line " + std::to_string(line) + ":\n  expected " + (more_a ? la : "<end>") +
             "\n  found    " + (more_b ? lb : "<end>");
    }
  }
}

class Golden : public ::testing::TestWithParam<GoldenCase> {
 protected:
  void SetUp() override { dir_ = slamlab::testing::fresh_test_dir("slamlab_golden_"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_P(Golden, ResultsEqualTheReference) {
#if defined(SLAMLAB_UNDER_ASAN)
  // The same executable code runs in the normal build's comparison; under the sanitizers
  // the particle cases alone would take minutes, and memory errors are the other tests' job.
  GTEST_SKIP() << "reference comparison: runs in the normal build";
#endif
  const GoldenCase& c = GetParam();
  const fs::path reference = kGolden / c.name;
  ASSERT_TRUE(fs::is_directory(reference))
      << reference << " is missing: run scripts/make_golden.sh";
  std::vector<std::string> args = c.args;
  const fs::path out = dir_ / "out";
  args.insert(args.end(), {"--no-frames", "--progress", "never", "--out", out.string()});
  const auto result = run_slamlab(args, dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  for (const char* file : {"landmarks.csv", "trajectory.csv"}) {
    const std::string expected = read_file(reference / file);
    const std::string actual = read_file(out / file);
    ASSERT_FALSE(expected.empty()) << reference / file;
    EXPECT_TRUE(expected == actual) << c.name << "/" << file << " differs from the reference, "
                                    << first_difference(expected, actual);
  }
  const auto expected = nlohmann::json::parse(read_file(reference / "metrics.json"));
  // A replay names its source: the tree's place is {src} in the reference.
  std::string actual_text = read_file(out / "metrics.json");
  const std::string src = SLAMLAB_SOURCE_DIR;
  for (std::size_t at = actual_text.find(src); at != std::string::npos;
       at = actual_text.find(src, at)) {
    actual_text.replace(at, src.size(), "{src}");
  }
  const auto actual = without_runtime(nlohmann::json::parse(actual_text));
  EXPECT_EQ(expected, actual) << c.name << "/metrics.json differs from the reference, "
                              << first_difference(expected.dump(2), actual.dump(2));
}

INSTANTIATE_TEST_SUITE_P(ShippedCases, Golden, ::testing::ValuesIn(read_cases()),
                         [](const ::testing::TestParamInfo<GoldenCase>& info) {
                           std::string name = info.param.name;
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

// The reference must cover what it claims: every shipped scenario has a case.
TEST(GoldenCases, CoverEveryShippedScenario) {
  const std::vector<GoldenCase> cases = read_cases();
  for (const auto& entry : fs::directory_iterator(fs::path(SLAMLAB_SOURCE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".json") continue;
    const std::string stem = entry.path().stem().string();
    bool found = false;
    for (const GoldenCase& c : cases) found = found || c.name == stem;
    EXPECT_TRUE(found) << entry.path() << " has no case in tests/data/golden/cases.txt";
  }
}

}  // namespace
