// The scenario loader: defaults, both landmark forms, *_std and *_cov, every kind of bad
// input the contract names (with the exact JSON path in the message), and the shipped files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace slamlab {
namespace {

const std::string kLabel = "test.json";

// The smallest valid scenario; cases below change one thing in it.
const std::string kMinimal = R"({
  "mode": "slam",
  "landmarks": [],
  "robot": {"speed": 0.1, "max_turn_rate": 1.0},
  "sensor": {"max_range": 0.5, "noise_std": [0.01, 0.02]},
  "path": {"waypoints": [[1, 0]]}
})";

// kMinimal with one replacement of `from` by `to`; fails the test if `from` is absent, so a
// case can never silently test the valid file.
std::string with(const std::string& from, const std::string& to,
                 const std::string& base = kMinimal) {
  const std::size_t at = base.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the base text";
  if (at == std::string::npos) return base;
  std::string text = base;
  text.replace(at, from.size(), to);
  return text;
}

std::string error_of(const std::string& text, const std::string& label = kLabel) {
  try {
    parse_scenario(text, label);
  } catch (const ScenarioError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(ScenarioLoad, MinimalFileGetsContractDefaults) {
  const Scenario s = parse_scenario(kMinimal, "dir/my-run.json");
  EXPECT_EQ(s.name, "my-run");
  EXPECT_EQ(s.description, "");
  EXPECT_EQ(s.problem, Problem::kSlam);
  EXPECT_EQ(s.filters, std::vector<std::string>{"ekf"});
  EXPECT_EQ(s.sim.seed, 1u);
  EXPECT_DOUBLE_EQ(s.sim.dt_s, 0.1);
  EXPECT_DOUBLE_EQ(s.sim.duration_s, 600.0);
  EXPECT_TRUE(s.sim.landmarks.empty());
  EXPECT_EQ(s.sim.robot.initial_pose, Pose2::Zero());
  EXPECT_EQ(s.sim.robot.initial_cov, Eigen::Matrix3d::Zero());
  EXPECT_DOUBLE_EQ(s.sim.robot.speed_mps, 0.1);
  EXPECT_DOUBLE_EQ(s.sim.robot.max_turn_rate_radps, 1.0);
  EXPECT_EQ(s.sim.robot.control_noise_cov, Eigen::Matrix2d::Zero());
  EXPECT_EQ(s.sim.robot.process_noise_cov, Eigen::Matrix3d::Zero());
  EXPECT_DOUBLE_EQ(s.sim.sensor.max_range_m, 0.5);
  ASSERT_EQ(s.sim.path.waypoints_m.size(), 1u);
  EXPECT_EQ(s.sim.path.waypoints_m[0], Eigen::Vector2d(1, 0));
  EXPECT_DOUBLE_EQ(s.sim.path.tolerance_m, 0.05);
  EXPECT_EQ(s.sim.path.loops, 1);
  EXPECT_DOUBLE_EQ(s.unscented.alpha, 1.0);
  EXPECT_DOUBLE_EQ(s.unscented.beta, 2.0);
  EXPECT_DOUBLE_EQ(s.unscented.kappa, 0.0);
  EXPECT_EQ(s.render.width_px, 1280);
  EXPECT_EQ(s.render.height_px, 720);
  EXPECT_EQ(s.render.every_steps, 0);
  EXPECT_DOUBLE_EQ(s.render.ellipse_sigma, 3.0);
  EXPECT_DOUBLE_EQ(s.render.ellipse_magnification, 1.0);
  EXPECT_FALSE(s.render.view3d);
  EXPECT_EQ(s.source_path, "dir/my-run.json");
  EXPECT_EQ(s.source_text, kMinimal);
}

TEST(ScenarioLoad, EveryKeyIsRead) {
  const std::string text = R"({
    "name": "full", "description": "all keys", "mode": "localization",
    "filters": ["ukf", "ekf"], "seed": 42, "dt": 0.05, "duration": 30,
    "landmarks": [[1, 2]],
    "robot": {"pose": [1, 2, 0.5], "pose_std": [0.1, 0.2, 0.3], "speed": 0.2,
              "max_turn_rate": 0.8, "control_noise_std": [0.01, 0.02],
              "process_noise_std": [0.001, 0.002, 0.003]},
    "sensor": {"max_range": 2, "noise_std": [0.05, 0.06]},
    "path": {"waypoints": [[0, 0], [1, 1.5]], "tolerance": 0.1, "loops": 3},
    "ukf": {"alpha": 0.5, "beta": 0, "kappa": -1},
    "render": {"width": 640, "height": 480, "every": 5, "ellipse_sigma": 2,
               "ellipse_magnification": 10, "view3d": true}
  })";
  const Scenario s = parse_scenario(text, "x.json");
  EXPECT_EQ(s.name, "full");
  EXPECT_EQ(s.description, "all keys");
  EXPECT_EQ(s.problem, Problem::kLocalization);
  EXPECT_EQ(s.filters, (std::vector<std::string>{"ukf", "ekf"}));
  EXPECT_EQ(s.sim.seed, 42u);
  EXPECT_DOUBLE_EQ(s.sim.dt_s, 0.05);
  EXPECT_DOUBLE_EQ(s.sim.duration_s, 30.0);
  EXPECT_EQ(s.sim.robot.initial_pose, Pose2(1, 2, 0.5));
  EXPECT_EQ(s.sim.robot.initial_cov,
            Eigen::Vector3d(0.1 * 0.1, 0.2 * 0.2, 0.3 * 0.3).asDiagonal().toDenseMatrix());
  EXPECT_DOUBLE_EQ(s.sim.robot.speed_mps, 0.2);
  EXPECT_DOUBLE_EQ(s.sim.robot.max_turn_rate_radps, 0.8);
  EXPECT_DOUBLE_EQ(s.sim.robot.control_noise_cov(0, 0), 0.01 * 0.01);
  EXPECT_DOUBLE_EQ(s.sim.robot.control_noise_cov(1, 1), 0.02 * 0.02);
  EXPECT_EQ(s.sim.robot.control_noise_cov(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(s.sim.robot.process_noise_cov(2, 2), 0.003 * 0.003);
  EXPECT_DOUBLE_EQ(s.sim.sensor.max_range_m, 2.0);
  EXPECT_DOUBLE_EQ(s.sim.sensor.noise_cov(0, 0), 0.05 * 0.05);
  EXPECT_DOUBLE_EQ(s.sim.sensor.noise_cov(1, 1), 0.06 * 0.06);
  ASSERT_EQ(s.sim.path.waypoints_m.size(), 2u);
  EXPECT_EQ(s.sim.path.waypoints_m[1], Eigen::Vector2d(1, 1.5));
  EXPECT_DOUBLE_EQ(s.sim.path.tolerance_m, 0.1);
  EXPECT_EQ(s.sim.path.loops, 3);
  EXPECT_DOUBLE_EQ(s.unscented.alpha, 0.5);
  EXPECT_DOUBLE_EQ(s.unscented.beta, 0.0);
  EXPECT_DOUBLE_EQ(s.unscented.kappa, -1.0);
  EXPECT_EQ(s.render.width_px, 640);
  EXPECT_EQ(s.render.height_px, 480);
  EXPECT_EQ(s.render.every_steps, 5);
  EXPECT_DOUBLE_EQ(s.render.ellipse_sigma, 2.0);
  EXPECT_DOUBLE_EQ(s.render.ellipse_magnification, 10.0);
  EXPECT_TRUE(s.render.view3d);
}

TEST(ScenarioLoad, InitialHeadingIsWrapped) {
  const Scenario s =
      parse_scenario(with(R"("speed": 0.1)", R"("pose": [0, 0, 4.0], "speed": 0.1)"), kLabel);
  EXPECT_NEAR(s.sim.robot.initial_pose(2), 4.0 - 2.0 * std::numbers::pi, 1e-12);
}

TEST(ScenarioLoad, CovarianceKeysGiveTheFullMatrix) {
  const std::string text =
      with(R"("speed": 0.1)",
           R"("pose_cov": [[0.04, 0.01, 0], [0.01, 0.09, 0], [0, 0, 0.01]],
                                   "control_noise_cov": [[1e-4, 0], [0, 4e-4]],
                                   "process_noise_cov": [[1e-6, 0, 0], [0, 1e-6, 0], [0, 0, 0]],
                                   "speed": 0.1)",
           with(R"("noise_std": [0.01, 0.02])", R"("noise_cov": [[1e-4, 1e-5], [1e-5, 4e-4]])"));
  const Scenario s = parse_scenario(text, kLabel);
  Eigen::Matrix3d pose_cov;
  pose_cov << 0.04, 0.01, 0, 0.01, 0.09, 0, 0, 0, 0.01;
  EXPECT_EQ(s.sim.robot.initial_cov, pose_cov);
  EXPECT_EQ(s.sim.robot.control_noise_cov(1, 1), 4e-4);
  EXPECT_EQ(s.sim.robot.process_noise_cov(2, 2), 0.0);  // semi-definite is allowed
  EXPECT_EQ(s.sim.sensor.noise_cov(0, 1), 1e-5);
  EXPECT_EQ(s.sim.sensor.noise_cov(1, 0), 1e-5);
}

TEST(ScenarioLoad, LandmarkPairsGetIdsInFileOrder) {
  const Scenario s = parse_scenario(
      with(R"("landmarks": [])", R"("landmarks": [[0, 0.4], [0.6, 0.2], [-1, 3]])"), kLabel);
  ASSERT_EQ(s.sim.landmarks.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s.sim.landmarks[static_cast<std::size_t>(i)].id, i + 1);
    EXPECT_EQ(s.sim.landmarks[static_cast<std::size_t>(i)].signature, 0);
  }
  EXPECT_DOUBLE_EQ(s.sim.landmarks[1].x_m, 0.6);
  EXPECT_DOUBLE_EQ(s.sim.landmarks[1].y_m, 0.2);
  EXPECT_DOUBLE_EQ(s.sim.landmarks[2].x_m, -1.0);
}

TEST(ScenarioLoad, LandmarkObjectsKeepIdAndSignature) {
  const Scenario s =
      parse_scenario(with(R"("landmarks": [])",
                          R"("landmarks": [{"id": 11, "x": 1, "y": 2, "signature": 5},
                            {"x": 3, "y": 4},
                            [5, 6]])"),
                     kLabel);
  ASSERT_EQ(s.sim.landmarks.size(), 3u);
  EXPECT_EQ(s.sim.landmarks[0].id, 11);
  EXPECT_EQ(s.sim.landmarks[0].signature, 5);
  EXPECT_DOUBLE_EQ(s.sim.landmarks[0].x_m, 1.0);
  EXPECT_DOUBLE_EQ(s.sim.landmarks[0].y_m, 2.0);
  EXPECT_EQ(s.sim.landmarks[1].id, 2);  // default: position in the file
  EXPECT_EQ(s.sim.landmarks[1].signature, 0);
  EXPECT_EQ(s.sim.landmarks[2].id, 3);
  EXPECT_DOUBLE_EQ(s.sim.landmarks[2].y_m, 6.0);
}

TEST(ScenarioLoad, SeedCoversTheFullUnsignedRange) {
  EXPECT_EQ(
      parse_scenario(with(R"("mode")", R"("seed": 18446744073709551615, "mode")"), kLabel).sim.seed,
      std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(parse_scenario(with(R"("mode")", R"("seed": 0, "mode")"), kLabel).sim.seed, 0u);
  EXPECT_EQ(parse_scenario(with(R"("mode")", R"("seed": 7.0, "mode")"), kLabel).sim.seed, 7u);
}

TEST(ScenarioLoad, NameDefaultsToFileStem) {
  EXPECT_EQ(parse_scenario(kMinimal, "scenarios/seed-slam.json").name, "seed-slam");
  EXPECT_EQ(parse_scenario(kMinimal, "/abs/path/other").name, "other");
}

TEST(ScenarioLoad, LoadScenarioReadsTheFile) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "slamlab_test_scenario_load.json";
  {
    std::ofstream out(file);
    out << kMinimal;
  }
  const Scenario s = load_scenario(file.string());
  EXPECT_EQ(s.name, "slamlab_test_scenario_load");
  EXPECT_EQ(s.source_path, file.string());
  EXPECT_EQ(s.source_text, kMinimal);
  std::filesystem::remove(file);
}

TEST(ScenarioLoad, MissingFileIsAScenarioError) {
  const std::string path = "/nonexistent/dir/none.json";
  try {
    load_scenario(path);
    FAIL() << "no error";
  } catch (const ScenarioError& error) {
    EXPECT_EQ(std::string(error.what()).rfind(path + ": ", 0), 0u) << error.what();
  }
}

// ---- bad input ----

struct BadCase {
  std::string label;     // test name
  std::string text;      // the file
  std::string expected;  // the whole message after "test.json: "
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.label; }

class ScenarioBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(ScenarioBadInput, GivesOneLineNamingFilePathExpectedAndFound) {
  const BadCase& c = GetParam();
  const std::string message = error_of(c.text);
  EXPECT_EQ(message, kLabel + ": " + c.expected);
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

// The estimator names as messages list them: "ekf", "ukf" or "x". Taken from the registry,
// which the loader follows, so adding an estimator does not break these cases.
std::string filter_names() {
  const std::vector<std::string> names = estimator_names();
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += (i + 1 == names.size()) ? " or " : ", ";
    out += "\"" + names[i] + "\"";
  }
  return out;
}

// The same for the estimators of one mode: all but those that solve the other problem.
std::string filter_names_except(const std::vector<std::string>& left_out) {
  std::vector<std::string> names;
  for (const std::string& n : estimator_names()) {
    if (std::find(left_out.begin(), left_out.end(), n) == left_out.end()) names.push_back(n);
  }
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += (i + 1 == names.size()) ? " or " : ", ";
    out += "\"" + names[i] + "\"";
  }
  return out;
}

// The association, sensor failure and particle keys.
std::vector<BadCase> association_cases() {
  const std::string sensor = R"("max_range": 0.5)";
  auto in_sensor = [&](const std::string& keys) { return with(sensor, sensor + ", " + keys); };
  const std::string methods = "\"known\", \"nearest\" or \"jcbb\"";
  const std::string any_method = methods + ", or an object giving one of them per filter";
  return {
      {"AssociationUnknown", in_sensor(R"("association": "closest")"),
       "sensor.association: expected " + any_method + ", found the string \"closest\""},
      {"AssociationIsNumber", in_sensor(R"("association": 1)"),
       "sensor.association: expected " + any_method + ", found 1"},
      {"AssociationForAFilterNotListed", in_sensor(R"("association": {"ukf": "jcbb"})"),
       "sensor.association.ukf: expected one of the keys ekf, found unknown key \"ukf\"; did "
       "you mean 'ekf'?"},
      {"AssociationPerFilterUnknownMethod", in_sensor(R"("association": {"ekf": "nn"})"),
       "sensor.association.ekf: expected " + methods + ", found the string \"nn\""},
      {"AssociationGateZero", in_sensor(R"("association_gate": 0)"),
       "sensor.association_gate: expected a probability > 0 and < 1, found 0"},
      {"AssociationGateOne", in_sensor(R"("association_gate": 1.0)"),
       "sensor.association_gate: expected a probability > 0 and < 1, found 1.0"},
      {"NewLandmarkGateBelowTheAssociationGate",
       in_sensor(R"("association_gate": 0.99, "new_landmark_gate": 0.9)"),
       "sensor.new_landmark_gate: expected a probability >= sensor.association_gate (0.99) and "
       "< 1, found 0.9"},
      {"AssociationGateAboveTheDefaultNewLandmarkGate", in_sensor(R"("association_gate": 0.99999)"),
       "sensor.association_gate: expected a probability <= sensor.new_landmark_gate (0.9999), "
       "found 0.99999"},
      {"UseSignatureIsString", in_sensor(R"("use_signature": "yes")"),
       "sensor.use_signature: expected true or false, found the string \"yes\""},
      {"MisidentificationNegative", in_sensor(R"("misidentification_probability": -0.1)"),
       "sensor.misidentification_probability: expected a probability from 0 to 1, found -0.1"},
      {"DetectionAboveOne", in_sensor(R"("detection_probability": 1.2)"),
       "sensor.detection_probability: expected a probability from 0 to 1, found 1.2"},
      {"DetectionIsString", in_sensor(R"("detection_probability": "high")"),
       "sensor.detection_probability: expected a probability from 0 to 1, found the string "
       "\"high\""},
      {"ClutterRateTooHigh", in_sensor(R"("clutter_rate": 101)"),
       "sensor.clutter_rate: expected a number from 0 to 100 (mean false sightings per scan), "
       "found 101"},
      {"ClutterRateNegative", in_sensor(R"("clutter_rate": -0.5)"),
       "sensor.clutter_rate: expected a number from 0 to 100 (mean false sightings per scan), "
       "found -0.5"},
      {"PruneLandmarksIsString", in_sensor(R"("association": "nearest", "prune_landmarks": "yes")"),
       "sensor.prune_landmarks: expected true, false or an integer from 1 to 1000 (misses "
       "beyond sightings), found the string \"yes\""},
      {"PruneLandmarksZero", in_sensor(R"("association": "nearest", "prune_landmarks": 0)"),
       "sensor.prune_landmarks: expected true, false or an integer from 1 to 1000 (misses "
       "beyond sightings), found 0"},
      {"PruneLandmarksWithKnownIdentities", in_sensor(R"("prune_landmarks": true)"),
       "sensor.prune_landmarks: expected false unless mode is \"slam\" and a filter associates "
       "by \"nearest\" or \"jcbb\" (known identities never start landmarks from clutter), "
       "found true"},
      {"PruneLandmarksInLocalization",
       with(R"("mode": "slam")", R"("mode": "localization")",
            in_sensor(R"("association": "jcbb", "prune_landmarks": 2)")),
       "sensor.prune_landmarks: expected false unless mode is \"slam\" and a filter associates "
       "by \"nearest\" or \"jcbb\" (known identities never start landmarks from clutter), "
       "found 2"},
      {"ConfirmSightingsZero", in_sensor(R"("confirm_sightings": 0)"),
       "sensor.confirm_sightings: expected an integer from 1 to 1000 (sightings before a "
       "landmark enters the state; 1: at once), found 0"},
      {"ConfirmWindowNegative", in_sensor(R"("confirm_sightings": 3, "confirm_window_s": -1)"),
       "sensor.confirm_window_s: expected a number of seconds > 0, found -1"},
      {"ConfirmInLocalization",
       with(R"("mode": "slam")", R"("mode": "localization")",
            in_sensor(R"("confirm_sightings": 3)")),
       "sensor.confirm_sightings: expected absent unless mode is \"slam\" (localization starts "
       "no landmarks), found 3"},
      {"ParticlesIsNumber", with(R"("mode")", R"("particles": 5, "mode")"),
       "particles: expected an object with count and resample_threshold, found 5"},
      {"ParticleCountZero", with(R"("mode")", R"("particles": {"count": 0}, "mode")"),
       "particles.count: expected an integer >= 1, found 0"},
      {"ParticleCountFractional", with(R"("mode")", R"("particles": {"count": 10.5}, "mode")"),
       "particles.count: expected an integer from 1 to 1000000, found 10.5"},
      {"ParticleCountTooLarge", with(R"("mode")", R"("particles": {"count": 2000000}, "mode")"),
       "particles.count: expected an integer from 1 to 1000000, found 2000000"},
      {"ResampleThresholdAboveOne",
       with(R"("mode")", R"("particles": {"resample_threshold": 1.5}, "mode")"),
       "particles.resample_threshold: expected a number from 0 to 1, found 1.5"},
      {"UnknownParticleKey", with(R"("mode")", R"("particles": {"cuont": 5}, "mode")"),
       "particles.cuont: expected one of the keys count, resample_threshold, found unknown key "
       "\"cuont\"; did you mean 'count'?"},
      {"LocalizationFilterInSlam", with(R"("mode")", R"("filters": ["ekf", "pf"], "mode")"),
       "filters[1]: expected a filter for mode \"slam\" (" + filter_names_except({"pf"}) +
           "), found the string \"pf\", which needs the known map of mode \"localization\""},
      {"SlamFilterInLocalization",
       with(R"("mode": "slam")", R"("mode": "localization", "filters": ["fastslam2"])"),
       "filters[0]: expected a filter for mode \"localization\" (" +
           filter_names_except({"fastslam1", "fastslam2", "graph"}) +
           "), found the string \"fastslam2\", which builds a map (mode \"slam\")"},
  };
}

std::vector<BadCase> bad_cases() {
  const std::string kNameRule =
      "name: expected a name of 1 to 255 bytes of UTF-8 text, not \".\" or \"..\", without '/', "
      "'\\' or control characters (it names a folder), found ";
  const std::string std3 = "[sx, sy, stheta] in m, m, rad, each >= 0 (3 numbers)";
  const std::string names = filter_names();
  return {
      // Not valid JSON: the trailing comma is on line 2, the '}' that trips the parser at
      // column 40.
      {"InvalidJsonTrailingComma", "{\n  \"mode\": \"slam\", \"landmarks\": [],\n}",
       "not valid JSON at line 3, column 1: unexpected '}'; expected string literal"},
      {"InvalidJsonTruncated", "{\"mode\": \"sl",
       "not valid JSON at line 1, column 13: invalid string: missing closing quote; last read: "
       "'\"sl'"},
      {"EmptyFile", "",
       "not valid JSON at line 1, column 1: unexpected end of input; expected '[', '{', or a "
       "literal"},
      {"TopLevelNotAnObject", "[1, 2]",
       "(top level): expected an object with the scenario keys, found [1,2]"},
      {"DuplicateKey", with(R"("speed": 0.1)", R"("speed": 0.1, "speed": 0.2)"),
       "robot.speed: expected each key once in its object, found it twice at line 4, column 27"},
      {"DuplicateKeyInListElement",
       with(R"("landmarks": [])", R"("landmarks": [[0, 0], {"x": 1, "y": 2, "x": 3}])"),
       "landmarks[1].x: expected each key once in its object, found it twice at line 3, column "
       "42"},
      // Missing required keys.
      {"MissingSpeed", with(R"("speed": 0.1, )", ""),
       "robot.speed: required key is missing (expected a number > 0)"},
      {"MissingMode", with(R"("mode": "slam",)", ""),
       "mode: required key is missing (expected \"localization\" or \"slam\")"},
      {"MissingMaxRange", with(R"("max_range": 0.5, )", ""),
       "sensor.max_range: required key is missing (expected a number > 0)"},
      {"MissingSensorNoise", with(R"(, "noise_std": [0.01, 0.02])", ""),
       "sensor.noise_std: required key is missing (expected [srange, sbearing] in m, rad, each "
       ">= 0; or a 2x2 sensor.noise_cov)"},
      {"MissingWaypoints", with(R"("waypoints": [[1, 0]])", R"("loops": 2)"),
       "path.waypoints: required key is missing (expected a non-empty list of [x, y] pairs in "
       "m)"},
      {"MissingLandmarks", with(R"("landmarks": [],)", ""),
       "landmarks: required key is missing (expected a list of [x, y] pairs or {\"id\", \"x\", "
       "\"y\", \"signature\"} objects; [] for none)"},
      {"MissingLandmarkY", with(R"("landmarks": [])", R"("landmarks": [[0, 0], {"x": 1}])"),
       "landmarks[1].y: required key is missing (expected a number, m)"},
      // Wrong type.
      {"SpeedIsString", with(R"("speed": 0.1)", R"("speed": "fast")"),
       "robot.speed: expected a number > 0, found the string \"fast\""},
      {"RobotIsNumber", with(R"("robot": {"speed": 0.1, "max_turn_rate": 1.0})", R"("robot": 3)"),
       "robot: expected an object with at least speed and max_turn_rate, found 3"},
      {"StdElementIsBool",
       with(R"("max_turn_rate": 1.0)", R"("max_turn_rate": 1.0, "control_noise_std": [0.1, true])"),
       "robot.control_noise_std[1]: expected a number >= 0, found true"},
      {"ViewIsNumber", with(R"("mode")", R"("render": {"view3d": 1}, "mode")"),
       "render.view3d: expected true or false, found 1"},
      {"NameIsNumber", with(R"("mode")", R"("name": 5, "mode")"), kNameRule + "5"},
      {"WaypointCoordinateIsNull",
       with(R"("waypoints": [[1, 0]])", R"("waypoints": [[1, 0], [2, 0], [3, null]])"),
       "path.waypoints[2][1]: expected a number from -1e6 to 1e6, found null"},
      {"LandmarkIsString", with(R"("landmarks": [])", R"("landmarks": [[0, 0], "L2"])"),
       "landmarks[1]: expected an [x, y] pair in m or an object {\"id\", \"x\", \"y\", "
       "\"signature\"}, found the string \"L2\""},
      // Wrong shape.
      {"StdTooShort",
       with(R"("max_turn_rate": 1.0)", R"("max_turn_rate": 1.0, "process_noise_std": [0.1, 0.1])"),
       "robot.process_noise_std: expected " + std3 + ", found [0.1,0.1]"},
      {"WaypointTriple", with(R"("waypoints": [[1, 0]])", R"("waypoints": [[1, 0], [1, 2, 3]])"),
       "path.waypoints[1]: expected an [x, y] pair in m (2 numbers), found [1,2,3]"},
      {"WaypointsEmpty", with(R"("waypoints": [[1, 0]])", R"("waypoints": [])"),
       "path.waypoints: expected a non-empty list of [x, y] pairs in m, found []"},
      {"CovNotSquare", with(R"("noise_std": [0.01, 0.02])", R"("noise_cov": [[1, 0], [0, 1, 0]])"),
       "sensor.noise_cov[1]: expected a row of 2 numbers, found [0,1,0]"},
      {"CovWrongSize",
       with(R"("noise_std": [0.01, 0.02])", R"("noise_cov": [[1, 0, 0], [0, 1, 0], [0, 0, 1]])"),
       "sensor.noise_cov: expected a 2x2 matrix (a list of 2 rows of 2 numbers), found "
       "[[1,0,0],[0,1,0],[0,0,1]]"},
      {"LandmarkPairTooLong",
       with(R"("landmarks": [])", R"("landmarks": [[0, 0], [1, 2], [3, 4, 5]])"),
       "landmarks[2]: expected an [x, y] pair in m (2 numbers), found [3,4,5]"},
      // Out of range.
      {"NegativeStd",
       with(R"("max_turn_rate": 1.0)", R"("max_turn_rate": 1.0, "control_noise_std": [0.1, -0.1])"),
       "robot.control_noise_std[1]: expected a number >= 0, found -0.1"},
      {"NegativeSensorStd", with(R"("noise_std": [0.01, 0.02])", R"("noise_std": [-0.01, 0.02])"),
       "sensor.noise_std[0]: expected a number >= 0, found -0.01"},
      {"ZeroDt", with(R"("mode")", R"("dt": 0, "mode")"),
       "dt: expected a number > 0 and <= duration (600.0), s, found 0"},
      {"DtLongerThanDuration", with(R"("mode")", R"("duration": 1, "dt": 2, "mode")"),
       "dt: expected a number > 0 and <= duration (1.0), s, found 2"},
      {"ZeroDuration", with(R"("mode")", R"("duration": 0, "mode")"),
       "duration: expected a number > 0, s, found 0"},
      {"ZeroMaxRange", with(R"("max_range": 0.5)", R"("max_range": 0)"),
       "sensor.max_range: expected a number > 0, found 0"},
      {"NegativeMaxRange", with(R"("max_range": 0.5)", R"("max_range": -2.5)"),
       "sensor.max_range: expected a number > 0, found -2.5"},
      {"ZeroSpeed", with(R"("speed": 0.1)", R"("speed": 0)"),
       "robot.speed: expected a number > 0, found 0"},
      {"ZeroTurnRate", with(R"("max_turn_rate": 1.0)", R"("max_turn_rate": 0.0)"),
       "robot.max_turn_rate: expected a number > 0, found 0.0"},
      {"ZeroTolerance",
       with(R"("waypoints": [[1, 0]])", R"("waypoints": [[1, 0]], "tolerance": 0)"),
       "path.tolerance: expected a number > 0, found 0"},
      {"ZeroLoops", with(R"("waypoints": [[1, 0]])", R"("waypoints": [[1, 0]], "loops": 0)"),
       "path.loops: expected an integer from 1 to 1000000, found 0"},
      {"FractionalLoops",
       with(R"("waypoints": [[1, 0]])", R"("waypoints": [[1, 0]], "loops": 1.5)"),
       "path.loops: expected an integer from 1 to 1000000, found 1.5"},
      {"NegativeSeed", with(R"("mode")", R"("seed": -1, "mode")"),
       "seed: expected an integer from 0 to 18446744073709551615, found -1"},
      {"FractionalSeed", with(R"("mode")", R"("seed": 1.5, "mode")"),
       "seed: expected an integer from 0 to 18446744073709551615, found 1.5"},
      {"SeedTooLarge", with(R"("mode")", R"("seed": 18446744073709551616, "mode")"),
       "seed: expected an integer from 0 to 18446744073709551615, found 1.8446744073709552e+19"},
      {"NumberTooLargeForADouble", with(R"("speed": 0.1)", R"("speed": 1e999)"),
       "not valid JSON at line 4, column 22: number overflow parsing '1e999'"},
      {"EmptyName", with(R"("mode")", R"("name": "", "mode")"), kNameRule + "an empty name"},
      {"NameWithSlash", with(R"("mode")", R"("name": "../x", "mode")"),
       kNameRule + "\"../x\", with a '/' at byte 3"},
      {"NameDotDot", with(R"("mode")", R"("name": "..", "mode")"),
       kNameRule + "\"..\", which names a folder reference"},
      {"UkfAlphaZero", with(R"("mode")", R"("ukf": {"alpha": 0}, "mode")"),
       "ukf.alpha: expected a number > 0, found 0"},
      {"UkfKappaTooSmall", with(R"("mode")", R"("ukf": {"kappa": -3}, "mode")"),
       "ukf.kappa: expected a number > -3 (so that alpha^2 (3 + kappa) > 0), found -3"},
      {"RenderWidthTooSmall", with(R"("mode")", R"("render": {"width": 32}, "mode")"),
       "render.width: expected an integer from 64 to 8192, found 32"},
      {"RenderMagnificationBelowOne",
       with(R"("mode")", R"("render": {"ellipse_magnification": 0.5}, "mode")"),
       "render.ellipse_magnification: expected a number >= 1, found 0.5"},
      {"NegativeLandmarkId",
       with(R"("landmarks": [])", R"("landmarks": [{"id": -4, "x": 0, "y": 0}])"),
       "landmarks[0].id: expected an integer >= 0, found -4"},
      {"DuplicateLandmarkId",
       with(R"("landmarks": [])",
            R"("landmarks": [{"id": 7, "x": 0, "y": 0}, [1, 1], {"id": 7, "x": 2, "y": 2}])"),
       "landmarks[2].id: expected a landmark id not used before, found 7, the id of "
       "landmarks[0] as well"},
      {"ExplicitIdCollidesWithDefault",
       with(R"("landmarks": [])", R"("landmarks": [{"id": 2, "x": 0, "y": 0}, [1, 1]])"),
       "landmarks[1]: expected a landmark id not used before, found 2, the id of landmarks[0] "
       "as well"},
      // Covariances that are not symmetric positive semi-definite.
      {"CovNotSymmetric",
       with(R"("speed": 0.1)",
            R"("pose_cov": [[1, 0.5, 0], [0.4, 1, 0], [0, 0, 1]], "speed": 0.1)"),
       "robot.pose_cov[1][0]: expected a symmetric matrix, equal to [0][1] = 0.5, found 0.4"},
      {"CovIndefinite", with(R"("noise_std": [0.01, 0.02])", R"("noise_cov": [[1, 2], [2, 1]])"),
       "sensor.noise_cov: expected a positive semi-definite matrix, found a matrix with "
       "eigenvalue -1"},
      {"CovNegativeDiagonal",
       with(R"("max_turn_rate": 1.0)",
            R"("max_turn_rate": 1.0, "control_noise_cov": [[-1e-4, 0], [0, 1e-4]])"),
       "robot.control_noise_cov: expected a positive semi-definite matrix, found a matrix with "
       "eigenvalue -0.0001"},
      // Unknown filter or mode.
      {"UnknownFilter", with(R"("mode")", R"("filters": ["ekf", "kalman"], "mode")"),
       "filters[1]: expected " + names + ", found the string \"kalman\""},
      {"FilterNotString", with(R"("mode")", R"("filters": [1], "mode")"),
       "filters[0]: expected a filter name (" + names + "), found 1"},
      {"FiltersEmpty", with(R"("mode")", R"("filters": [], "mode")"),
       "filters: expected a non-empty list of filter names (" + names + "), found []"},
      {"FiltersNotList", with(R"("mode")", R"("filters": "ekf", "mode")"),
       "filters: expected a non-empty list of filter names (" + names +
           "), found the string "
           "\"ekf\""},
      {"DuplicateFilter", with(R"("mode")", R"("filters": ["ukf", "ekf", "ukf"], "mode")"),
       "filters[2]: expected each filter once, found \"ukf\" again (already filters[0])"},
      {"UnknownMode", with(R"("mode": "slam")", R"("mode": "mapping")"),
       "mode: expected \"localization\" or \"slam\", found the string \"mapping\""},
      {"ModeWrongCase", with(R"("mode": "slam")", R"("mode": "SLAM")"),
       "mode: expected \"localization\" or \"slam\", found the string \"SLAM\""},
      // Unknown keys, with a suggestion when one is near.
      {"UnknownRobotKeyTypo", with(R"("speed": 0.1)", R"("sped": 0.1)"),
       "robot.sped: expected one of the keys pose, pose_std, pose_cov, speed, max_turn_rate, "
       "control_noise_std, control_noise_cov, process_noise_std, process_noise_cov, model, "
       "wheelbase, encoder_offset, laser_offset, max_steering, found "
       "unknown key \"sped\"; did you mean 'speed'?"},
      {"UnknownTopKeyTransposed", with(R"("mode")", R"("seeed": 3, "mode")"),
       "seeed: expected one of the keys name, description, mode, filters, seed, dt, duration, "
       "landmarks, robot, sensor, path, ukf, render, particles, graph, found unknown key "
       "\"seeed\"; did "
       "you mean 'seed'?"},
      {"UnknownKeyFarFromAll", with(R"("max_range": 0.5)", R"("max_range": 0.5, "colour": 1)"),
       "sensor.colour: expected one of the keys max_range, noise_std, noise_cov, association, "
       "association_gate, new_landmark_gate, use_signature, misidentification_probability, "
       "detection_probability, clutter_rate, prune_landmarks, confirm_sightings, "
       "confirm_window_s, found unknown key \"colour\""},
      {"UnknownPathKey",
       with(R"("waypoints": [[1, 0]])", R"("waypoints": [[1, 0]], "tolerence": 1)"),
       "path.tolerence: expected one of the keys waypoints, tolerance, loops, found unknown key "
       "\"tolerence\"; did you mean 'tolerance'?"},
      {"UnknownUkfKey", with(R"("mode")", R"("ukf": {"aplha": 1}, "mode")"),
       "ukf.aplha: expected one of the keys alpha, beta, kappa, found unknown key \"aplha\"; "
       "did you mean 'alpha'?"},
      {"UnknownRenderKey", with(R"("mode")", R"("render": {"widht": 100}, "mode")"),
       "render.widht: expected one of the keys width, height, every, ellipse_sigma, "
       "ellipse_magnification, view3d, found unknown key \"widht\"; did you mean 'width'?"},
      {"UnknownLandmarkKey",
       with(R"("landmarks": [])", R"("landmarks": [[0, 0], {"x": 1, "y": 2, "sig": 1}])"),
       "landmarks[1].sig: expected one of the keys id, x, y, signature, found unknown key "
       "\"sig\"; did you mean 'signature'?"},
      {"UnknownLandmarkKeyOneLetter",
       with(R"("landmarks": [])", R"("landmarks": [{"x": 1, "y": 2, "z": 3}])"),
       "landmarks[0].z: expected one of the keys id, x, y, signature, found unknown key \"z\"; "
       "did you mean 'x'?"},
      {"UnknownKeyBeatsMissingKey", with(R"("speed": 0.1)", R"("Speed": 0.1)"),
       "robot.Speed: expected one of the keys pose, pose_std, pose_cov, speed, max_turn_rate, "
       "control_noise_std, control_noise_cov, process_noise_std, process_noise_cov, model, "
       "wheelbase, encoder_offset, laser_offset, max_steering, found "
       "unknown key \"Speed\"; did you mean 'speed'?"},
      // Both forms of one covariance.
      {"BothStdAndCov",
       with(R"("max_turn_rate": 1.0)",
            R"("max_turn_rate": 1.0, "control_noise_std": [0.1, 0.1],
               "control_noise_cov": [[0.01, 0], [0, 0.01]])"),
       "robot.control_noise_cov: expected either robot.control_noise_std or "
       "robot.control_noise_cov, found both robot.control_noise_std and robot.control_noise_cov"},
      {"BothSensorStdAndCov",
       with(R"("noise_std": [0.01, 0.02])",
            R"("noise_std": [0.01, 0.02], "noise_cov": [[1, 0], [0, 1]])"),
       "sensor.noise_cov: expected either sensor.noise_std or sensor.noise_cov, found both "
       "sensor.noise_std and sensor.noise_cov"},
  };
}

INSTANTIATE_TEST_SUITE_P(Contract, ScenarioBadInput, ::testing::ValuesIn(bad_cases()),
                         [](const ::testing::TestParamInfo<BadCase>& param_info) {
                           return param_info.param.label;
                         });
INSTANTIATE_TEST_SUITE_P(AssociationKeys, ScenarioBadInput,
                         ::testing::ValuesIn(association_cases()),
                         [](const ::testing::TestParamInfo<BadCase>& param_info) {
                           return param_info.param.label;
                         });

TEST(ScenarioLoad, AssociationFailureAndParticleDefaultsKeepThePerfectSensor) {
  const Scenario s = parse_scenario(kMinimal, kLabel);
  EXPECT_EQ(s.sim.estimators.association.method, AssociationMethod::kKnown);
  EXPECT_EQ(s.sim.estimators.method_for("ekf"), AssociationMethod::kKnown);
  EXPECT_DOUBLE_EQ(s.sim.estimators.association.pairing_gate_probability, 0.99);
  EXPECT_DOUBLE_EQ(s.sim.estimators.association.new_landmark_probability, 0.9999);
  EXPECT_TRUE(s.sim.estimators.association.use_signature);
  EXPECT_EQ(s.sim.sensor.detection_probability, 1.0);
  EXPECT_EQ(s.sim.sensor.misidentification_probability, 0.0);
  EXPECT_EQ(s.sim.sensor.clutter_rate, 0.0);
  EXPECT_EQ(s.sim.estimators.particles.count, 500);
  EXPECT_DOUBLE_EQ(s.sim.estimators.particles.resample_threshold, 0.5);
}

TEST(ScenarioLoad, AssociationFailureAndParticleKeysAreRead) {
  const Scenario s = parse_scenario(
      with(R"("max_range": 0.5)",
           R"("max_range": 0.5, "association": "jcbb", "association_gate": 0.95,
              "new_landmark_gate": 0.999, "use_signature": false,
              "misidentification_probability": 0.1, "detection_probability": 0.8,
              "clutter_rate": 2.5)",
           with(R"("mode")", R"("particles": {"count": 64, "resample_threshold": 0.25}, "mode")")),
      kLabel);
  EXPECT_EQ(s.sim.estimators.association.method, AssociationMethod::kJcbb);
  EXPECT_DOUBLE_EQ(s.sim.estimators.association.pairing_gate_probability, 0.95);
  EXPECT_DOUBLE_EQ(s.sim.estimators.association.new_landmark_probability, 0.999);
  EXPECT_FALSE(s.sim.estimators.association.use_signature);
  EXPECT_DOUBLE_EQ(s.sim.sensor.misidentification_probability, 0.1);
  EXPECT_DOUBLE_EQ(s.sim.sensor.detection_probability, 0.8);
  EXPECT_DOUBLE_EQ(s.sim.sensor.clutter_rate, 2.5);
  EXPECT_EQ(s.sim.estimators.particles.count, 64);
  EXPECT_DOUBLE_EQ(s.sim.estimators.particles.resample_threshold, 0.25);
  EXPECT_EQ(s.sim.estimators.association.prune_misses, 0);  // off unless asked for
}

TEST(ScenarioLoad, PruneLandmarksTrueOrAMissCount) {
  const std::string nearest = R"("max_range": 0.5, "association": "nearest", )";
  const Scenario on =
      parse_scenario(with(R"("max_range": 0.5)", nearest + R"("prune_landmarks": true)"), kLabel);
  EXPECT_EQ(on.sim.estimators.association.prune_misses, 3);
  const Scenario count =
      parse_scenario(with(R"("max_range": 0.5)", nearest + R"("prune_landmarks": 7)"), kLabel);
  EXPECT_EQ(count.sim.estimators.association.prune_misses, 7);
  const Scenario off =
      parse_scenario(with(R"("max_range": 0.5)", nearest + R"("prune_landmarks": false)"), kLabel);
  EXPECT_EQ(off.sim.estimators.association.prune_misses, 0);
}

TEST(ScenarioLoad, ConfirmSightingsAndWindowAreRead) {
  const Scenario off = parse_scenario(with(R"("max_range": 0.5)", R"("max_range": 0.5)"), kLabel);
  EXPECT_EQ(off.sim.estimators.provisional.confirm_sightings, 1);  // off unless asked for
  const Scenario on =
      parse_scenario(with(R"("max_range": 0.5)",
                          R"("max_range": 0.5, "confirm_sightings": 4, "confirm_window_s": 1.5)"),
                     kLabel);
  EXPECT_EQ(on.sim.estimators.provisional.confirm_sightings, 4);
  EXPECT_DOUBLE_EQ(on.sim.estimators.provisional.confirm_window_s, 1.5);
}

TEST(ScenarioLoad, AssociationPerFilterLeavesTheOthersKnown) {
  const Scenario s = parse_scenario(
      with(R"("max_range": 0.5)", R"("max_range": 0.5, "association": {"ukf": "nearest"})",
           with(R"("mode")", R"("filters": ["ekf", "ukf"], "mode")")),
      kLabel);
  EXPECT_EQ(s.sim.estimators.method_for("ukf"), AssociationMethod::kNearest);
  EXPECT_EQ(s.sim.estimators.method_for("ekf"), AssociationMethod::kKnown);
}

TEST(ScenarioLoad, FiltersOfTheRightModeAreAccepted) {
  const Scenario slam =
      parse_scenario(with(R"("mode")", R"("filters": ["fastslam1", "fastslam2"], "mode")"), kLabel);
  EXPECT_EQ(slam.filters, (std::vector<std::string>{"fastslam1", "fastslam2"}));
  const Scenario localization = parse_scenario(
      with(R"("mode": "slam")", R"("mode": "localization", "filters": ["pf", "ekf"])"), kLabel);
  EXPECT_EQ(localization.filters, (std::vector<std::string>{"pf", "ekf"}));
}

TEST(ScenarioErrors, InvalidJsonPositionCountsCharactersNotBytes) {
  // "é" is two bytes in UTF-8 but one column for the reader of the file: the x is byte 23
  // but column 22.
  const std::string message = error_of("{\"description\": \"é\", x}");
  EXPECT_EQ(message.rfind(kLabel + ": not valid JSON at line 1, column 22: ", 0), 0u) << message;
}

TEST(ScenarioErrors, ContractFiltersAreAccepted) {
  // The contract requires at least these two, whatever else the registry offers.
  const Scenario s =
      parse_scenario(with(R"("mode")", R"("filters": ["ekf", "ukf"], "mode")"), kLabel);
  EXPECT_EQ(s.filters, (std::vector<std::string>{"ekf", "ukf"}));
}

TEST(ScenarioErrors, MessageNamesTheFileAsGiven) {
  const std::string message =
      error_of(with(R"("speed": 0.1)", R"("speed": -1)"), "some/dir/run.json");
  EXPECT_EQ(message, "some/dir/run.json: robot.speed: expected a number > 0, found -1");
}

TEST(ScenarioErrors, LongFoundValuesAreShortened) {
  std::string long_list = "[";
  for (int i = 0; i < 100; ++i) long_list += (i ? ", " : "") + std::to_string(i);
  long_list += "]";
  const std::string message = error_of(
      with(R"("max_turn_rate": 1.0)", R"("max_turn_rate": 1.0, "pose_std": )" + long_list));
  EXPECT_LT(message.size(), 250u) << message;
  EXPECT_NE(message.find("robot.pose_std: expected [sx, sy, stheta]"), std::string::npos)
      << message;
  EXPECT_NE(message.find("found a list of 100 elements"), std::string::npos) << message;
}

TEST(ScenarioErrors, NearlySymmetricCovIsAccepted) {
  // Round-off from printing a computed matrix must not be refused.
  const Scenario s = parse_scenario(
      with(R"("noise_std": [0.01, 0.02])",
           R"("noise_cov": [[1e-4, 3.0000000000000001e-5], [3.0000000000000004e-5, 4e-4]])"),
      kLabel);
  EXPECT_NEAR(s.sim.sensor.noise_cov(0, 1), 3e-5, 1e-18);
}

// ---- the shipped scenarios ----

std::vector<std::filesystem::path> shipped_scenarios() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(SLAMLAB_SOURCE_DIR) / "scenarios")) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The size limits of input_checks, each refused naming the key and the limit before any
// element is read; the largest allowed size is accepted.
std::string pairs(std::size_t count) {
  std::string list = "[";
  for (std::size_t i = 0; i < count; ++i) list += (i ? ",[" : "[") + std::to_string(i % 7) + ",0]";
  return list + "]";
}

TEST(ScenarioLimits, TooManyWaypointsAreRefusedNamingTheLimit) {
  EXPECT_EQ(error_of(with(R"("waypoints": [[1, 0]])", "\"waypoints\": " + pairs(1000001))),
            "test.json: path.waypoints: expected at most 1000000 waypoints, found 1000001");
}

TEST(ScenarioLimits, StepCountIsCheckedWithoutOverflow) {
  EXPECT_EQ(error_of(with(R"("mode")", R"("duration": 1e19, "mode")")),
            "test.json: duration: expected at most 10000000 steps (duration / dt), found "
            "duration / dt = 1e+20");
  EXPECT_EQ(error_of(with(R"("mode")", R"("dt": 1e-300, "mode")")),
            "test.json: dt: expected at most 10000000 steps (duration / dt), found duration / "
            "dt = 6e+302");
  // The largest run allowed: exactly the limit.
  EXPECT_NO_THROW(
      parse_scenario(with(R"("mode")", R"("duration": 1e6, "dt": 0.1, "mode")"), kLabel));
  EXPECT_EQ(error_of(with(R"("mode")", R"("duration": 10000001, "dt": 1, "mode")")),
            "test.json: dt: expected at most 10000000 steps (duration / dt), found duration / "
            "dt = 10000001.0");
}

TEST(ScenarioLimits, DeepNestingAndLongStringsAreRefusedBeforeParsing) {
  const std::string deep =
      error_of(with(R"("mode")", "\"description\": " + std::string(100000, '[') + "\"mode\""));
  EXPECT_EQ(deep.rfind("test.json: description[0]", 0), 0u) << deep;
  EXPECT_NE(deep.find("expected lists and objects nested at most 64 levels deep, found deeper "
                      "nesting at line 2, column 81"),
            std::string::npos)
      << deep;
  EXPECT_LT(deep.size(), 1000u);
}

TEST(ScenarioLimits, AFileNameThatIsNoPathComponentNeedsAName) {
  EXPECT_EQ(error_of(kMinimal,
                     "dir/a\x01"
                     "b.json"),
            "dir/a\\x01b.json: name: expected a name of 1 to 255 bytes of UTF-8 text, not \".\" "
            "or \"..\", without '/', '\\' or control characters (it names a folder) when not "
            "given, found \"a\\x01b\", with a control character at byte 2, taken from the file "
            "name");
  EXPECT_EQ(parse_scenario(with(R"("mode")", R"("name": "ok", "mode")"),
                           "dir/a\x01"
                           "b.json")
                .name,
            "ok");
}

TEST(ScenarioLimits, AMessageKeepsItsReasonAfterANul) {
  const std::string message = error_of(with(R"("mode": "slam")", R"("mode": "sl\u0000am")"));
  EXPECT_EQ(message,
            "test.json: mode: expected \"localization\" or \"slam\", found the string "
            "\"sl\\u0000am\"");
}

TEST(ShippedScenarios, EveryFileLoads) {
  const auto files = shipped_scenarios();
  ASSERT_GE(files.size(), 3u);
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    Scenario s;
    ASSERT_NO_THROW(s = load_scenario(file.string()));
    EXPECT_EQ(s.name, file.stem().string());  // the output folder matches the file
    EXPECT_FALSE(s.description.empty());
    // At least EKF and UKF, side by side (the contract); others may join them.
    ASSERT_GE(s.filters.size(), 2u);
    EXPECT_EQ(std::vector<std::string>(s.filters.begin(), s.filters.begin() + 2),
              (std::vector<std::string>{"ekf", "ukf"}));
    EXPECT_GT(s.sim.robot.control_noise_cov.trace(), 0.0);
    EXPECT_GT(s.sim.sensor.noise_cov.trace(), 0.0);
  }
}

Scenario shipped(const std::string& name) {
  return load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/" + name + ".json");
}

TEST(ShippedScenarios, SeedLocalizationIsTheLabExercise) {
  const Scenario s = shipped("seed-localization");
  EXPECT_EQ(s.problem, Problem::kLocalization);
  EXPECT_EQ(s.sim.landmarks.size(), 7u);
  EXPECT_DOUBLE_EQ(s.sim.robot.speed_mps, 0.1);
  EXPECT_DOUBLE_EQ(s.sim.sensor.max_range_m, 0.5);
  // A closed path: it ends where the robot starts.
  const Eigen::Vector2d start = s.sim.robot.initial_pose.head<2>();
  EXPECT_LE((s.sim.path.waypoints_m.back() - start).norm(), s.sim.path.tolerance_m);
  for (const Landmark& l : s.sim.landmarks) {
    EXPECT_GE(l.x_m, 0.0);
    EXPECT_LE(l.x_m, 1.5);
    EXPECT_GE(l.y_m, 0.0);
    EXPECT_LE(l.y_m, 1.5);
  }
}

TEST(ShippedScenarios, SeedSlamHasTheSeedsSixLandmarks) {
  const Scenario s = shipped("seed-slam");
  EXPECT_EQ(s.problem, Problem::kSlam);
  const std::vector<Eigen::Vector2d> expected = {{0, 0.4},    {0.6, 0.2}, {0.9, 0.3},
                                                 {1.25, 0.8}, {0.8, 1.2}, {0.2, 1.2}};
  ASSERT_EQ(s.sim.landmarks.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(s.sim.landmarks[i].id, static_cast<int>(i) + 1);
    EXPECT_EQ(Eigen::Vector2d(s.sim.landmarks[i].x_m, s.sim.landmarks[i].y_m), expected[i]);
  }
  EXPECT_EQ(s.sim.robot.initial_pose, Pose2::Zero());
  // Loop closure: landmark 1 is in range of the last waypoint.
  const Eigen::Vector2d landmark1(0, 0.4);
  EXPECT_LT((s.sim.path.waypoints_m.back() - landmark1).norm(), s.sim.sensor.max_range_m);
}

TEST(ShippedScenarios, FactoryIsLargeAndReturnsToStart) {
  const Scenario s = shipped("factory");
  EXPECT_EQ(s.problem, Problem::kSlam);
  EXPECT_GE(s.sim.landmarks.size(), 50u);
  double max_x = 0, max_y = 0;
  for (const Landmark& l : s.sim.landmarks) {
    max_x = std::max(max_x, l.x_m);
    max_y = std::max(max_y, l.y_m);
  }
  EXPECT_GT(max_x, 30.0);
  EXPECT_GT(max_y, 15.0);
  const Eigen::Vector2d start = s.sim.robot.initial_pose.head<2>();
  EXPECT_LE((s.sim.path.waypoints_m.back() - start).norm(), s.sim.path.tolerance_m);
}

}  // namespace
}  // namespace slamlab
