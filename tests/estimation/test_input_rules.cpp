// One rule set for the estimators' settings: a value the scenario refuses is refused in a
// slamlab log too, for the same reason (the settings' own first_invalid), each message naming
// its file and its key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "replay/input_error.hpp"
#include "replay/slamlab_log.hpp"
#include "scenario/scenario.hpp"
#include "support/temp_dir.hpp"

namespace slamlab {
namespace {

namespace fs = std::filesystem;

struct Case {
  const char* section;  // scenario key
  const char* key;
  const char* value;     // as written in both files
  const char* log_line;  // the log's line with the same value
};

// The text from "expected" up to the end of the message: the reason and what was found.
std::string reason(const std::string& message) {
  const std::size_t at = message.find("expected");
  return at == std::string::npos ? "(no expected in: " + message + ")" : message.substr(at);
}

TEST(InputRules, ARefusedSettingIsRefusedInTheScenarioAndInTheLogForTheSameReason) {
  const fs::path dir = slamlab::testing::fresh_test_dir("input_rules_");
  std::ifstream in(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/seed-localization.json");
  const nlohmann::json base = nlohmann::json::parse(in);
  const Case cases[] = {
      {"ukf", "alpha", "0", "unscented 0 2 0"},
      {"ukf", "beta", "-1", "unscented 1 -1 0"},
      {"ukf", "kappa", "-3", "unscented 1 2 -3"},
      {"particles", "count", "0", "particles 0 0.5"},
      {"particles", "resample_threshold", "1.5", "particles 100 1.5"},
  };
  for (const Case& c : cases) {
    nlohmann::json scenario = base;
    scenario[c.section][c.key] = nlohmann::json::parse(c.value);
    std::string scenario_message;
    try {
      parse_scenario(scenario.dump(), "bad.json");
      ADD_FAILURE() << "scenario accepted " << c.section << "." << c.key << " = " << c.value;
    } catch (const ScenarioError& e) {
      scenario_message = e.what();
    }
    const fs::path log = dir / "bad.log";
    std::ofstream(log, std::ios::binary) << "slamlab-log 2\n"
                                         << c.log_line << "\nu 0 0.1 0\nz 0.5 1 1.0 0.1\nend 1\n";
    std::string log_message;
    try {
      read_slamlab_log(log.string());
      ADD_FAILURE() << "log accepted " << c.log_line;
    } catch (const ReplayInputError& e) {
      log_message = e.what();
      EXPECT_EQ(e.line(), 2) << log_message;
    }
    const std::string key = std::string(c.section) + "." + c.key;
    EXPECT_EQ(scenario_message.rfind("bad.json: " + key + ": expected", 0), 0u) << scenario_message;
    EXPECT_EQ(log_message.rfind(log.string(), 0), 0u) << log_message;
    EXPECT_NE(log_message.find(std::string(" ") + c.key + ": expected"), std::string::npos)
        << log_message;
    EXPECT_EQ(reason(scenario_message), reason(log_message)) << key;
    EXPECT_NE(reason(log_message).find(std::string("found ") + c.value), std::string::npos)
        << log_message;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace slamlab
