// run.json read back under the rules every reader shares: bounded nesting, each key once,
// each filter once, names that are path components, and every refusal a message naming the
// file and the key instead of a parser's exception.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "results/record_io.hpp"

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

// The message of the refusal of text, or a failure when it is accepted or throws otherwise.
std::string refusal(const std::string& text) {
  try {
    record_from_json(text, "out/run.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}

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

}  // namespace
