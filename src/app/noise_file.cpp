#include "app/noise_file.hpp"

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "replay/input_error.hpp"

namespace slamlab {

namespace {

constexpr const char* kFormat = "slamlab-noise 1";

enum class Range { kPositive, kNonNegative, kAny, kProbability };

struct Key {
  const char* name;
  Range range;
  std::function<double&(MrclamNoiseDefaults&)> field;
  bool optional = false;  // missing: 0 (the consider parameters, off)
};

const std::vector<Key>& keys() {
  static const std::vector<Key> k{
      {"range_std_m", Range::kPositive,
       [](MrclamNoiseDefaults& n) -> double& { return n.range_std_m; }},
      {"bearing_std_rad", Range::kPositive,
       [](MrclamNoiseDefaults& n) -> double& { return n.bearing_std_rad; }},
      {"v_std_mps", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.v_std_mps; }},
      {"omega_std_radps", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.omega_std_radps; }},
      {"process_std_m", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.process_std_m; }},
      {"process_std_rad", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.process_std_rad; }},
      {"initial_std_m", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.initial_std_m; }},
      {"initial_std_rad", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.initial_std_rad; }},
      {"gate_probability", Range::kProbability,
       [](MrclamNoiseDefaults& n) -> double& { return n.gate_probability; }},
      {"command_delay_s", Range::kAny,
       [](MrclamNoiseDefaults& n) -> double& { return n.calibration.command_delay_s; }},
      {"v_scale", Range::kPositive,
       [](MrclamNoiseDefaults& n) -> double& { return n.calibration.v_scale; }},
      {"omega_scale", Range::kPositive,
       [](MrclamNoiseDefaults& n) -> double& { return n.calibration.omega_scale; }},
      {"sighting_delay_s", Range::kAny,
       [](MrclamNoiseDefaults& n) -> double& { return n.calibration.sighting_delay_s; }},
      {"range_bias_m", Range::kAny,
       [](MrclamNoiseDefaults& n) -> double& { return n.calibration.range_bias_m; }},
      {"range_scale", Range::kPositive,
       [](MrclamNoiseDefaults& n) -> double& { return n.calibration.range_scale; }},
      {"range_off_axis_per_rad2", Range::kAny,
       [](MrclamNoiseDefaults& n) -> double& { return n.calibration.range_off_axis_per_rad2; }},
      {"bearing_bias_rad", Range::kAny,
       [](MrclamNoiseDefaults& n) -> double& { return n.calibration.bearing_bias_rad; }},
      {"consider_landmark_position_std_m", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.consider.landmark_position_std_m; }, true},
      {"consider_range_bias_std_m", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.consider.range_bias_std_m; }, true},
      {"consider_bearing_bias_std_rad", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.consider.bearing_bias_std_rad; }, true},
      {"consider_white_range_std_m", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.consider.white_range_std_m; }, true},
      {"consider_white_bearing_std_rad", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.consider.white_bearing_std_rad; }, true},
      {"consider_bias_correlation_time_s", Range::kNonNegative,
       [](MrclamNoiseDefaults& n) -> double& { return n.consider.bias_correlation_time_s; }, true},
  };
  return k;
}

const char* expected(Range r) {
  switch (r) {
    case Range::kPositive:
      return "a number > 0";
    case Range::kNonNegative:
      return "a number >= 0";
    case Range::kProbability:
      return "a number in [0, 1)";
    case Range::kAny:
      break;
  }
  return "a number";
}

bool in_range(double v, Range r) {
  switch (r) {
    case Range::kPositive:
      return v > 0.0;
    case Range::kNonNegative:
      return v >= 0.0;
    case Range::kProbability:
      return v >= 0.0 && v < 1.0;
    case Range::kAny:
      break;
  }
  return true;
}

}  // namespace

std::string noise_file_text(const MrclamNoiseDefaults& noise, const std::string& fitted_on) {
  nlohmann::ordered_json j;
  j["format"] = kFormat;
  j["fitted_on"] = fitted_on;
  MrclamNoiseDefaults n = noise;
  for (const Key& k : keys()) j[k.name] = k.field(n);
  return j.dump(2) + "\n";
}

MrclamNoiseDefaults read_noise_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReplayInputError(path, 0, "cannot open the noise file");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw ReplayInputError(path, 0, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) throw ReplayInputError(path, 0, "expected a JSON object");
  if (!j.contains("format") || !j["format"].is_string() || j["format"] != kFormat) {
    throw ReplayInputError(path, 0, std::string("key 'format': expected \"") + kFormat + "\"");
  }
  if (j.contains("fitted_on") && !j["fitted_on"].is_string())
    throw ReplayInputError(path, 0, "key 'fitted_on': expected a string");
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = it.key() == "format" || it.key() == "fitted_on";
    for (const Key& k : keys()) known = known || it.key() == k.name;
    if (!known) throw ReplayInputError(path, 0, "key '" + it.key() + "': unknown key");
  }
  MrclamNoiseDefaults n;
  for (const Key& k : keys()) {
    if (!j.contains(k.name) && k.optional) continue;
    if (!j.contains(k.name))
      throw ReplayInputError(
          path, 0, std::string("key '") + k.name + "': missing, expected " + expected(k.range));
    const nlohmann::json& v = j[k.name];
    if (!v.is_number() || !in_range(v.get<double>(), k.range))
      throw ReplayInputError(path, 0,
                             std::string("key '") + k.name + "': expected " + expected(k.range) +
                                 ", found " + v.dump());
    k.field(n) = v.get<double>();
  }
  return n;
}

}  // namespace slamlab
