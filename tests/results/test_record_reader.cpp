// run.json read back under the rules every reader shares: bounded nesting, each key once,
// each filter once, names that are path components, and every refusal a message naming the
// file and the key instead of a parser's exception.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "results/record_io.hpp"
#include "results/record_refusal.hpp"

namespace {

using namespace slamlab;

std::string good_text() {
  RunRecord r;
  r.scenario_name = "tiny";
  r.problem = Problem::kLocalization;
  r.dt_s = 0.1;
  r.t_s = {0.0};
  r.true_pose = {Pose2::Zero()};
  r.command = {Control{}};
  r.scan = {Scan{}};
  FilterTrack t;
  t.name = "ekf";
  t.mean = {Pose2::Zero()};
  t.pose_cov = {Eigen::Matrix3d::Identity()};
  r.filters.push_back(t);
  return record_to_json(r);
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string refusal(const std::string& text) { return slamlab::testing::record_refusal(text); }

TEST(RecordReader, TheGoodTextIsRead) {
  EXPECT_EQ(record_from_json(good_text(), "run.json").filters.size(), 1u);
  // A record made without a scenario has no name, which names no folder either.
  EXPECT_EQ(record_from_json(replaced(good_text(), "\"tiny\"", "\"\""), "run.json").scenario_name,
            "");
}

TEST(RecordReader, DeepNestingIsRefusedBeforeTheParserRecurses) {
  const std::string message = refusal(replaced(good_text(), "\"tiny\"", std::string(100000, '[')));
  EXPECT_NE(message.find("out/run.json: scenario_name"), std::string::npos) << message;
  EXPECT_NE(message.find("nested at most 64 levels deep"), std::string::npos) << message;
}

TEST(RecordReader, AKeyGivenTwiceIsRefused) {
  const std::string message = refusal(replaced(good_text(), "\"seed\":", "\"seed\":1,\"seed\":"));
  EXPECT_NE(message.find("out/run.json: seed: expected each key once"), std::string::npos)
      << message;
}

TEST(RecordReader, AFilterGivenTwiceIsRefused) {
  const std::string text = good_text();
  const std::size_t begin = text.find("{", text.find("\"filters\":"));
  const std::size_t end = text.find("],\"format\"");
  ASSERT_NE(end, std::string::npos) << "test bug: the writer's key order changed";
  const std::string track = text.substr(begin, end - begin);
  const std::string message = refusal(text.substr(0, end) + "," + track + text.substr(end));
  EXPECT_NE(message.find("filters[1].name: expected each filter once"), std::string::npos)
      << message;
}

TEST(RecordReader, AnUnknownFilterIsRefused) {
  const std::string message = refusal(replaced(good_text(), "\"ekf\"", "\"kalman\""));
  EXPECT_NE(message.find("filters[0].name: expected the name of an estimator"), std::string::npos)
      << message;
}

TEST(RecordReader, ANameThatIsNoPathComponentIsRefused) {
  for (const char* name : {"\"..\"", "\"a/b\"", "\"a\\u0000b\""}) {
    const std::string message = refusal(replaced(good_text(), "\"tiny\"", name));
    EXPECT_NE(message.find("scenario_name: expected a name of 1 to 255 bytes"), std::string::npos)
        << message;
  }
  // The NUL is shown escaped and the reason after it survives.
  const std::string message = refusal(replaced(good_text(), "\"tiny\"", "\"a\\u0000b\""));
  EXPECT_NE(message.find("\"a\\x00b\", with a control character at byte 2"), std::string::npos)
      << message;
}

TEST(RecordReader, AWronglyTypedFieldNamesTheFileAndKey) {
  const std::string message =
      refusal(replaced(good_text(), "\"format\":\"slamlab run record\"", "\"format\":3"));
  EXPECT_NE(message.find("out/run.json: format"), std::string::npos) << message;
  const std::string big =
      refusal(replaced(good_text(), "\"diverged_step\":-1", "\"diverged_step\":1e400"));
  EXPECT_NE(big.find("out/run.json"), std::string::npos) << big;
  const std::string wide =
      refusal(replaced(good_text(), "\"diverged_step\":-1", "\"diverged_step\":4294967296"));
  EXPECT_NE(wide.find("filters[0].diverged_step: expected an integer of 32 bits"),
            std::string::npos)
      << wide;
}

// A record with a landmark, a waypoint and a sighting, for the value rules.
std::string world_text() {
  RunRecord r;
  r.scenario_name = "tiny";
  r.problem = Problem::kLocalization;
  r.dt_s = 0.5;
  r.t_s = {0.0, 0.5};
  r.true_pose = {Pose2(1.25, 0, 0), Pose2(1.5, 0, 0)};
  r.command = {Control{}, Control{}};
  r.scan = {Scan{}, Scan{Sighting{7, 2.5, 0.25, 0}}};
  r.true_landmarks = {Landmark{7, 3.75, 0.0, 0}, Landmark{8, 4.75, 0.0, 0}};
  r.waypoints_m = {Eigen::Vector2d(6.25, 0.0)};
  return record_to_json(r);
}

TEST(RecordReader, WorldCoordinatesFollowTheScenarioRules) {
  const std::string text = world_text();
  EXPECT_EQ(record_from_json(text, "run.json").true_landmarks.size(), 2u);
  const struct {
    const char* from;
    const char* to;
    const char* message;
  } cases[] = {
      {"[7,3.75,", "[7,1e308,",
       "true_landmarks[0][1]: expected a number from -1e6 to 1e6, found 1e+308"},
      {"[6.25,", "[-2e6,",
       "waypoints_m[0][0]: expected a number from -1e6 to 1e6, found -2000000.0"},
      {"[1.5,0.0,0.0]", "[1.5,1e7,0.0]",
       "steps[1].true_pose[1]: expected a number from -1e6 to 1e6, found 10000000.0"},
      {"[7,2.5,", "[7,3e6,",
       "steps[1].scan[0][1]: expected a number from -1e6 to 1e6, found 3000000.0"},
      {"\"t\":0.5", "\"t\":-0.5", "steps[1].t: expected a time not before the step's before (0.0)"},
      {"[8,4.75,", "[7,4.75,",
       "true_landmarks[1][0]: expected each landmark id once, found 7 again (already "
       "true_landmarks[0])"},
  };
  for (const auto& c : cases) {
    const std::string message = refusal(replaced(text, c.from, c.to));
    EXPECT_NE(message.find(std::string("out/run.json: ") + c.message), std::string::npos)
        << c.to << ": " << message;
  }
}

TEST(RecordReader, AWrongTypeSaysWhatWasFound) {
  const struct {
    const char* from;
    const char* to;
    const char* message;
  } cases[] = {
      {"\"seed\":0", "\"seed\":\"x\"", "seed: expected an integer >= 0, found \"x\""},
      {"\"dt_s\":0.1", "\"dt_s\":[1]", "dt_s: expected a number, found a list of 1"},
      {"\"dt_s\":0.1", "\"dt_s\":null", "dt_s: expected a number, found null"},
      {"\"mean_b64\":[\"AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA\"]", "\"mean_b64\":[{}]",
       "filters[0].mean_b64[0]: expected a base64 string, found an object"},
      {"\"diverged_step\":-1", "\"diverged_step\":0.5",
       "filters[0].diverged_step: expected an integer of 32 bits, found 0.5"},
  };
  for (const auto& c : cases) {
    const std::string message = refusal(replaced(good_text(), c.from, c.to));
    EXPECT_NE(message.find(std::string("out/run.json: ") + c.message), std::string::npos)
        << c.to << ": " << message;
  }
}

}  // namespace
