#include "scenario/scenario_sections.hpp"

#include <algorithm>

namespace slamlab::scenario_input {
namespace {

const std::vector<std::string> kSensorKeys = {"max_range",
                                              "noise_std",
                                              "noise_cov",
                                              "association",
                                              "association_gate",
                                              "new_landmark_gate",
                                              "use_signature",
                                              "misidentification_probability",
                                              "detection_probability",
                                              "clutter_rate",
                                              "prune_landmarks",
                                              "confirm_sightings",
                                              "confirm_window_s"};
// The largest clutter_rate: Poisson draws by a product of uniforms need exp(-rate) to be a
// normal double, and a scan of a hundred false sightings is already all clutter.
constexpr double kMaxClutterRate = 100.0;

void read_sensor_itself(const JsonReader& reader, const json& sensor, SensorOptions* out) {
  const json* range = find(sensor, "max_range");
  if (!range) reader.missing("sensor.max_range", "a number > 0");
  out->max_range_m = reader.number(*range, "sensor.max_range", "a number > 0", positive);
  auto cov = read_std_or_cov(reader, sensor, "sensor", "noise", 2,
                             "[srange, sbearing] in m, rad, each >= 0");
  if (!cov) {
    reader.missing("sensor.noise_std",
                   "[srange, sbearing] in m, rad, each >= 0; or a 2x2 sensor.noise_cov");
  }
  out->noise_cov = *cov;
}

AssociationMethod read_association_method(const JsonReader& reader, const json& value,
                                          const std::string& path, const std::string& expected) {
  if (value == "known") return AssociationMethod::kKnown;
  if (value == "nearest") return AssociationMethod::kNearest;
  if (value == "jcbb") return AssociationMethod::kJcbb;
  reader.fail(path, expected, value);
}

// sensor.association and its gates: one method for every filter, or an object
// naming a method per filter (filters it does not name keep identities, "known").
void read_association(const JsonReader& reader, const json& sensor,
                      const std::vector<std::string>& filters, EstimatorOptions* out) {
  const std::string methods = "\"known\", \"nearest\" or \"jcbb\"";
  if (const json* association = find(sensor, "association")) {
    const std::string expected = methods + ", or an object giving one of them per filter";
    if (association->is_object()) {
      reader.check_object(*association, "sensor.association", filters, expected);
      for (const std::string& f : filters) {
        if (const json* method = find(*association, f)) {
          out->association_by_filter.emplace_back(
              f, read_association_method(reader, *method, join("sensor.association", f), methods));
        }
      }
    } else {
      out->association.method =
          read_association_method(reader, *association, "sensor.association", expected);
    }
  }
  if (const json* gate = find(sensor, "association_gate")) {
    out->association.pairing_gate_probability =
        reader.number(*gate, "sensor.association_gate", "a probability > 0 and < 1",
                      [](double p) { return p > 0.0 && p < 1.0; });
  }
  if (const json* gate = find(sensor, "new_landmark_gate")) {
    const double lower = out->association.pairing_gate_probability;
    out->association.new_landmark_probability = reader.number(
        *gate, "sensor.new_landmark_gate",
        "a probability >= sensor.association_gate (" + dump(json(lower)) + ") and < 1",
        [lower](double p) { return p >= lower && p < 1.0; });
  } else if (out->association.new_landmark_probability <
             out->association.pairing_gate_probability) {
    reader.fail("sensor.association_gate",
                "a probability <= sensor.new_landmark_gate (" +
                    dump(json(out->association.new_landmark_probability)) + ")",
                *find(sensor, "association_gate"));
  }
  if (const json* use = find(sensor, "use_signature")) {
    if (!use->is_boolean()) reader.fail("sensor.use_signature", "true or false", *use);
    out->association.use_signature = use->get<bool>();
  }
}

// sensor.prune_landmarks: false, true (kDefaultPruneMisses) or the miss margin.
// Refused where no filter could use it, so a file never believes it prunes when it does not.
constexpr int kDefaultPruneMisses = 3;
void read_pruning(const JsonReader& reader, const json& sensor, Problem problem,
                  const std::vector<std::string>& filters, EstimatorOptions* out) {
  const json* prune = find(sensor, "prune_landmarks");
  if (!prune) return;
  const std::string expected = "true, false or an integer from 1 to 1000 (misses beyond sightings)";
  if (prune->is_boolean()) {
    out->association.prune_misses = prune->get<bool>() ? kDefaultPruneMisses : 0;
  } else {
    out->association.prune_misses =
        reader.integer(*prune, "sensor.prune_landmarks", expected, 1, 1000);
  }
  if (out->association.prune_misses == 0) return;
  const bool used = problem == Problem::kSlam &&
                    std::any_of(filters.begin(), filters.end(), [&](const std::string& f) {
                      return out->method_for(f) != AssociationMethod::kKnown;
                    });
  if (!used) {
    reader.fail("sensor.prune_landmarks",
                "false unless mode is \"slam\" and a filter associates by \"nearest\" or \"jcbb\" "
                "(known identities never start landmarks from clutter)",
                *prune);
  }
}

// sensor.confirm_sightings and sensor.confirm_window_s: the tentative landmarks
// (ProvisionalParams). Refused outside SLAM, where no landmark is ever started.
void read_confirmation(const JsonReader& reader, const json& sensor, Problem problem,
                       EstimatorOptions* out) {
  const json* count = find(sensor, "confirm_sightings");
  const json* window = find(sensor, "confirm_window_s");
  if (count) {
    out->provisional.confirm_sightings = reader.integer(
        *count, "sensor.confirm_sightings",
        "an integer from 1 to 1000 (sightings before a landmark enters the state; 1: at once)", 1,
        1000);
  }
  if (window) {
    out->provisional.confirm_window_s =
        reader.number(*window, "sensor.confirm_window_s", "a number of seconds > 0", positive);
  }
  if (problem != Problem::kSlam && (count || window)) {
    reader.fail(count ? "sensor.confirm_sightings" : "sensor.confirm_window_s",
                "absent unless mode is \"slam\" (localization starts no landmarks)",
                count ? *count : *window);
  }
}

void read_sensor_failures(const JsonReader& reader, const json& sensor, SensorOptions* out) {
  auto probability = [](double p) { return p >= 0.0 && p <= 1.0; };
  if (const json* p = find(sensor, "misidentification_probability")) {
    out->misidentification_probability = reader.number(*p, "sensor.misidentification_probability",
                                                       "a probability from 0 to 1", probability);
  }
  if (const json* p = find(sensor, "detection_probability")) {
    out->detection_probability =
        reader.number(*p, "sensor.detection_probability", "a probability from 0 to 1", probability);
  }
  if (const json* rate = find(sensor, "clutter_rate")) {
    out->clutter_rate =
        reader.number(*rate, "sensor.clutter_rate",
                      "a number from 0 to " + std::to_string(static_cast<int>(kMaxClutterRate)) +
                          " (mean false sightings per scan)",
                      [](double r) { return r >= 0.0 && r <= kMaxClutterRate; });
  }
}

}  // namespace

void read_sensor(const JsonReader& reader, const json& sensor, Problem problem,
                 const std::vector<std::string>& filters, SensorOptions* sensor_out,
                 EstimatorOptions* estimators_out) {
  reader.check_object(sensor, "sensor", kSensorKeys, "an object with max_range and noise_std");
  read_sensor_itself(reader, sensor, sensor_out);
  read_association(reader, sensor, filters, estimators_out);
  read_pruning(reader, sensor, problem, filters, estimators_out);
  read_confirmation(reader, sensor, problem, estimators_out);
  read_sensor_failures(reader, sensor, sensor_out);
}

}  // namespace slamlab::scenario_input
