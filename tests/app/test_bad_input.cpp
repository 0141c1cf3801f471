// Bad scenario files through the real executable: exit status 2, one message on stderr that
// names the file, the JSON path, what was expected and what was found, and nothing written
// to the output folder (the contract in shared/spec/scenario.md, "Bad input").
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include "support/cli.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using slamlab::testing::read_file;
using slamlab::testing::Result;
using slamlab::testing::run_slamlab;

// A valid scenario; each case replaces one piece of it.
const std::string kGood = R"({
  "mode": "slam",
  "filters": ["ekf", "ukf"],
  "dt": 0.1,
  "landmarks": [[0.5, 0.5]],
  "robot": {"speed": 0.1, "max_turn_rate": 1.0, "control_noise_std": [0.01, 0.01]},
  "sensor": {"max_range": 0.5, "noise_std": [0.01, 0.02]},
  "path": {"waypoints": [[0.3, 0]]}
})";

std::string replaced(const std::string& from, const std::string& to) {
  const std::size_t at = kGood.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "test bug: '" << from << "' not in the good scenario";
    return kGood;
  }
  std::string text = kGood;
  text.replace(at, from.size(), to);
  return text;
}

// Each test gets its own folder, removed afterwards; the scratch files of a run live in it,
// apart from the --out folder under test.
class CliBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = slamlab::testing::fresh_test_dir("slamlab_cli_");
    fs::create_directories(dir_ / "scratch");
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& file_name, const std::string& text) const {
    const fs::path path = dir_ / file_name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  fs::path dir_;
};

// Exactly one non-empty line: text ending in the only newline.
::testing::AssertionResult is_one_line(const std::string& text) {
  if (text.empty()) return ::testing::AssertionFailure() << "stderr is empty";
  const std::size_t newline = text.find('\n');
  if (newline == 0) return ::testing::AssertionFailure() << "stderr starts with an empty line";
  if (newline != std::string::npos && newline + 1 != text.size()) {
    return ::testing::AssertionFailure() << "stderr has more than one line:\n" << text;
  }
  return ::testing::AssertionSuccess();
}

struct BadFile {
  std::string label;
  std::string text;
  // Pieces the one message must contain, in this order: the JSON path and what was expected
  // and found (the file name is checked separately).
  std::vector<std::string> pieces;
};

void PrintTo(const BadFile& c, std::ostream* os) { *os << c.label; }

std::vector<BadFile> bad_files() {
  return {
      {"InvalidJson",
       replaced(R"("dt": 0.1,)", R"("dt": 0.1,,)"),
       {"not valid JSON at line 4, column 13"}},
      {"MissingRequiredKey",
       replaced(R"("speed": 0.1, )", ""),
       {"robot.speed", "required key is missing", "expected a number > 0"}},
      {"WrongType",
       replaced(R"("speed": 0.1)", R"("speed": "slow")"),
       {"robot.speed", "expected a number > 0", "found", "\"slow\""}},
      {"WrongShape",
       replaced(R"("control_noise_std": [0.01, 0.01])", R"("control_noise_std": [0.01])"),
       {"robot.control_noise_std", "expected [sv, somega]", "found [0.01]"}},
      {"NegativeStd",
       replaced(R"("control_noise_std": [0.01, 0.01])", R"("control_noise_std": [0.01, -0.1])"),
       {"robot.control_noise_std[1]", "expected a number >= 0", "found -0.1"}},
      {"ZeroDt",
       replaced(R"("dt": 0.1)", R"("dt": 0)"),
       {"dt:", "expected a number > 0", "found 0"}},
      {"MaxRangeZero",
       replaced(R"("max_range": 0.5)", R"("max_range": 0)"),
       {"sensor.max_range", "expected a number > 0", "found 0"}},
      {"MaxRangeNegative",
       replaced(R"("max_range": 0.5)", R"("max_range": -1)"),
       {"sensor.max_range", "expected a number > 0", "found -1"}},
      {"WaypointCoordinateWrongType",
       replaced(R"("waypoints": [[0.3, 0]])", R"("waypoints": [[0.3, 0], [1, "a"]])"),
       {"path.waypoints[1][1]", "expected a number", "found", "\"a\""}},
      {"CovNotSymmetric",
       replaced(R"("speed": 0.1)",
                R"("pose_cov": [[1, 0, 0], [0, 1, 0.2], [0, 0.3, 1]], "speed": 0.1)"),
       {"robot.pose_cov[2][1]", "expected a symmetric matrix", "found 0.3"}},
      {"CovIndefinite",
       replaced(R"("noise_std": [0.01, 0.02])", R"("noise_cov": [[0.01, 0.1], [0.1, 0.01]])"),
       {"sensor.noise_cov", "expected a positive semi-definite matrix", "found"}},
      {"UnknownFilter",
       replaced(R"(["ekf", "ukf"])", R"(["ekf", "kalman"])"),
       {"filters[1]", "expected", "\"ekf\"", "found", "\"kalman\""}},
      {"UnknownMode",
       replaced(R"("mode": "slam")", R"("mode": "mapping")"),
       {"mode:", "expected", "\"localization\" or \"slam\"", "found", "\"mapping\""}},
      {"UnknownKeyWithTypo",
       replaced(R"("max_range")", R"("max_rnage")"),
       {"sensor.max_rnage", "expected", "found unknown key", "did you mean 'max_range'?"}},
      {"UnknownTopLevelKey",
       replaced(R"("dt": 0.1,)", R"("dt": 0.1, "colour": "red",)"),
       {"colour", "expected", "found unknown key"}},
      {"BothStdAndCov",
       replaced(R"("noise_std": [0.01, 0.02])",
                R"("noise_std": [0.01, 0.02], "noise_cov": [[1e-4, 0], [0, 4e-4]])"),
       {"sensor.noise_cov", "expected", "sensor.noise_std", "found both"}},
      // Association, sensor failures, particles, filters that fit one mode only.
      {"UnknownAssociation",
       replaced(R"("max_range": 0.5)", R"("max_range": 0.5, "association": "closest")"),
       {"sensor.association", "expected \"known\", \"nearest\" or \"jcbb\"", "found",
        "\"closest\""}},
      {"AssociationForAnUnlistedFilter",
       replaced(R"("max_range": 0.5)",
                R"("max_range": 0.5, "association": {"ekf": "jcbb", "ukv": "nearest"})"),
       {"sensor.association.ukv", "expected one of the keys ekf, ukf", "did you mean 'ukf'?"}},
      {"AssociationGateOne",
       replaced(R"("max_range": 0.5)", R"("max_range": 0.5, "association_gate": 1)"),
       {"sensor.association_gate", "expected a probability > 0 and < 1", "found 1"}},
      {"MisidentificationAboveOne",
       replaced(R"("max_range": 0.5)", R"("max_range": 0.5, "misidentification_probability": 1.5)"),
       {"sensor.misidentification_probability", "expected a probability from 0 to 1", "found 1.5"}},
      {"NegativeClutterRate",
       replaced(R"("max_range": 0.5)", R"("max_range": 0.5, "clutter_rate": -1)"),
       {"sensor.clutter_rate", "expected a number from 0 to 100", "found -1"}},
      {"PruneLandmarksWithKnownIdentities",
       replaced(R"("max_range": 0.5)", R"("max_range": 0.5, "prune_landmarks": true)"),
       {"sensor.prune_landmarks", "expected false unless mode is \"slam\"", "\"nearest\"",
        "found true"}},
      {"ZeroParticles",
       replaced(R"("dt": 0.1,)", R"("dt": 0.1, "particles": {"count": 0},)"),
       {"particles.count", "expected an integer >= 1", "found 0"}},
      {"LocalizationFilterInSlam",
       replaced(R"(["ekf", "ukf"])", R"(["ekf", "pf"])"),
       {"filters[1]", "expected a filter for mode \"slam\"", "found the string \"pf\"",
        "known map"}},
      // Limits: each breach names the key and the limit.
      {"DeepNestingInAValue",
       replaced(R"("dt": 0.1,)", R"("dt": 0.1, "description": )" + std::string(100000, '[')),
       {"description[0][0]", "expected lists and objects nested at most 64 levels deep",
        "found deeper nesting at line 4, column 92"}},
      {"DeepNestingInAWaypoint",
       replaced(R"([[0.3, 0]])", "[[0.3, 0], " + std::string(100000, '[')),
       {"path.waypoints[1]", "nested at most 64 levels deep"}},
      {"DeepNestingAsTheWholeFile", std::string(100000, '['), {"nested at most 64 levels deep"}},
      {"DurationOverflowsTheStepCount",
       replaced(R"("dt": 0.1,)", R"("dt": 0.1, "duration": 1e19,)"),
       {"dt:", "expected at most 10000000 steps (duration / dt)", "found duration / dt = 1e+20"}},
      {"DtUnderflowsTheStepCount",
       replaced(R"("dt": 0.1,)", R"("dt": 1e-300,)"),
       {"dt:", "expected at most 10000000 steps (duration / dt)", "found"}},
      {"TooManyLoops",
       replaced(R"([[0.3, 0]])", R"([[0.3, 0]], "loops": 1000000000)"),
       {"path.loops", "expected an integer from 1 to 1000000", "found 1000000000"}},
      {"LandmarkFarAway",
       replaced(R"([[0.5, 0.5]])", R"([[1e308, 0.5]])"),
       {"landmarks[0][0]", "expected a number from -1e6 to 1e6", "found 1e+308"}},
      {"OverlongDescription",
       replaced(R"("dt": 0.1,)",
                R"("dt": 0.1, "description": ")" + std::string((1 << 20) + 1, 'x') + "\","),
       {"description:", "expected a string of at most 1048576 bytes",
        "found a string of 1048577 bytes at line 4"}},
      {"DuplicateFilter",
       replaced(R"(["ekf", "ukf"])", R"(["ekf", "ukf", "ekf"])"),
       {"filters[2]", "expected each filter once", "already filters[0]"}},
      {"OverlongNumberAtItsPlace",
       replaced(R"("speed": 0.1)", R"("speed": 1)" + std::string(400, '0')),
       {"not valid JSON at line 6, column 22", "number overflow"}},
      // Names are path components; what they hold is shown escaped, the reason kept.
      {"NameDotDot",
       replaced(R"("dt": 0.1,)", R"("dt": 0.1, "name": "..",)"),
       {"name:", "expected a name of 1 to 255 bytes", "found \"..\", which names a folder"}},
      {"NameWithNul",
       replaced(R"("dt": 0.1,)", R"("dt": 0.1, "name": "a\u0000b",)"),
       {"name:", "found \"a\\x00b\", with a control character at byte 2"}},
      {"EscapedControlCharacterInAValue",
       replaced(R"("mode": "slam")", R"("mode": "sl\u001b[2J")"),
       {"mode:", "expected", "found the string \"sl\\u001b[2J\""}},
      {"RawControlAndInvalidBytesInAValue",
       replaced(R"("mode": "slam")", "\"mode\": \"sl\x1b[2J\xff\""),
       {"not valid JSON at line 2, column 14", "control character U+001B"}},
      {"InvalidUtf8InAValue",
       replaced(R"("mode": "slam")", "\"mode\": \"sl\xff\""),
       {"not valid JSON at line 2"}},
  };
}

// Every byte of a message is printable: no control byte but the final newline, and valid
// UTF-8 (the escapes of input_checks::printable).
::testing::AssertionResult is_printable(const std::string& text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && !(c == '\n' && i + 1 == text.size())) || c == 0x7F) {
      return ::testing::AssertionFailure() << "control byte " << int{c} << " at " << i;
    }
  }
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) continue;
    std::size_t length = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
    if (length == 0 || i + length > text.size()) {
      return ::testing::AssertionFailure() << "invalid UTF-8 at " << i;
    }
    for (std::size_t k = 1; k < length; ++k) {
      if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) {
        return ::testing::AssertionFailure() << "invalid UTF-8 at " << i;
      }
    }
    i += length - 1;
  }
  return ::testing::AssertionSuccess();
}

class CliBadFile : public CliBadInput, public ::testing::WithParamInterface<BadFile> {
 protected:
  // The message names the file and holds every piece, in order.
  void expect_message(const std::string& err, const fs::path& file) const {
    EXPECT_TRUE(is_one_line(err));
    EXPECT_TRUE(is_printable(err));
    EXPECT_LT(err.size(), 2000u) << "a message quotes a bounded part of what it found";
    EXPECT_NE(err.find(file.string()), std::string::npos) << "file not named: " << err;
    std::size_t at = 0;
    for (const std::string& piece : GetParam().pieces) {
      const std::size_t found = err.find(piece, at);
      EXPECT_NE(found, std::string::npos)
          << "'" << piece << "' missing or out of order in: " << err;
      if (found != std::string::npos) at = found + piece.size();
    }
  }
};

TEST_P(CliBadFile, ValidateRefusesWithExitStatus2AndOneMessage) {
  const fs::path file = write("bad.json", GetParam().text);
  const Result r = run_slamlab({"validate", file.string()}, dir_ / "scratch");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.out, "") << "a refused file must not be reported on stdout";
  expect_message(r.err, file);
}

TEST_P(CliBadFile, RunRefusesAndWritesNothing) {
  const fs::path file = write("bad.json", GetParam().text);
  const fs::path out = dir_ / "out";
  const Result r =
      run_slamlab({"run", file.string(), "--out", out.string(), "--no-frames"}, dir_ / "scratch");
  EXPECT_EQ(r.status, 2) << r.err;
  expect_message(r.err, file);
  EXPECT_TRUE(!fs::exists(out) || fs::is_empty(out)) << "something was written to " << out;
}

INSTANTIATE_TEST_SUITE_P(Contract, CliBadFile, ::testing::ValuesIn(bad_files()),
                         [](const ::testing::TestParamInfo<BadFile>& param_info) {
                           return param_info.param.label;
                         });

TEST_F(CliBadInput, RunLeavesAnExistingOutputFolderUntouched) {
  const fs::path file = write("bad.json", replaced(R"("dt": 0.1)", R"("dt": -0.1)"));
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "earlier results";
  const Result r =
      run_slamlab({"run", file.string(), "--out", out.string(), "--no-frames"}, dir_ / "scratch");
  EXPECT_EQ(r.status, 2) << r.err;
  std::vector<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    names.push_back(fs::relative(entry.path(), out).string());
  }
  EXPECT_EQ(names, std::vector<std::string>{"keep.txt"});
  EXPECT_EQ(read_file(out / "keep.txt"), "earlier results");
}

TEST_F(CliBadInput, FiltersOptionRefusesAFilterOfTheOtherProblem) {
  const fs::path file = write("good.json", kGood);  // a slam scenario
  const fs::path out = dir_ / "out";
  const Result r = run_slamlab(
      {"run", file.string(), "--filters", "ekf,pf", "--out", out.string(), "--no-frames"},
      dir_ / "scratch");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(is_one_line(r.err));
  EXPECT_NE(r.err.find("--filters: 'pf' does not solve slam"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CliBadInput, MissingFileIsBadInput) {
  const fs::path file = dir_ / "does-not-exist.json";
  const Result r = run_slamlab({"validate", file.string()}, dir_ / "scratch");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(is_one_line(r.err));
  EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
}

// The counterpart: the same template unchanged is accepted, so the refusals above are due to
// the one change each case makes.
TEST_F(CliBadInput, ValidateAcceptsTheGoodTemplate) {
  const fs::path file = write("good.json", kGood);
  const Result r = run_slamlab({"validate", file.string()}, dir_ / "scratch");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind(file.string() + ": ok", 0), 0u) << r.out;
}

TEST_F(CliBadInput, ValidateAcceptsEveryShippedScenario) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(SLAMLAB_SOURCE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".json") continue;
    ++count;
    SCOPED_TRACE(entry.path().string());
    const Result r = run_slamlab({"validate", entry.path().string()}, dir_ / "scratch");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.out.rfind(entry.path().string() + ": ok", 0), 0u) << r.out;
  }
  EXPECT_GE(count, 3);
}

}  // namespace
