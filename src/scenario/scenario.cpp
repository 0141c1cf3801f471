#include "scenario/scenario.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/input_checks.hpp"
#include "scenario/json_reader.hpp"
#include "scenario/scenario_sections.hpp"

namespace slamlab {
namespace {

using namespace scenario_input;

// The top-level keys, in the order messages list them; each section's own keys are beside
// its reader (scenario_sections.hpp).
const std::vector<std::string> kTopKeys = {
    "name",  "description", "mode", "filters", "seed",   "dt",        "duration", "landmarks",
    "robot", "sensor",      "path", "ukf",     "render", "particles", "graph"};

std::string default_name(const std::string& file_label) {
  std::string base = std::filesystem::path(file_label).filename().string();
  const std::string ext = ".json";
  if (base.size() > ext.size() && base.compare(base.size() - ext.size(), ext.size(), ext) == 0) {
    base.resize(base.size() - ext.size());
  }
  return base;
}

}  // namespace

ScenarioError::ScenarioError(const std::string& message)
    : std::runtime_error(input_checks::printable(message)) {}

Scenario parse_scenario(const std::string& json_text, const std::string& file_label) {
  const JsonReader reader(file_label);
  const json doc = parse_document(json_text, reader, file_label);

  Scenario scenario;
  scenario.source_path = file_label;
  scenario.source_text = json_text;
  reader.check_object(doc, "", kTopKeys, "an object with the scenario keys");

  scenario.name = default_name(file_label);
  if (const json* name = find(doc, "name")) {
    scenario.name = reader.string(*name, "name", input_checks::kPathComponentRule);
    if (const auto problem = input_checks::path_component_problem(scenario.name)) {
      reader.fail_text("name", input_checks::kPathComponentRule, *problem);
    }
  } else if (const auto problem = input_checks::path_component_problem(scenario.name)) {
    reader.fail_text("name", input_checks::kPathComponentRule + std::string(" when not given"),
                     *problem + ", taken from the file name");
  }
  if (const json* description = find(doc, "description")) {
    scenario.description = reader.string(*description, "description", "a string");
  }

  const std::string modes = "\"localization\" or \"slam\"";
  const json* mode = find(doc, "mode");
  if (!mode) reader.missing("mode", modes);
  if (*mode == "localization") {
    scenario.problem = Problem::kLocalization;
  } else if (*mode == "slam") {
    scenario.problem = Problem::kSlam;
  } else {
    reader.fail("mode", modes, *mode);
  }

  if (const json* filters = find(doc, "filters")) {
    scenario.filters = read_filters(reader, *filters, scenario.problem);
  }

  SimulationOptions& sim = scenario.sim;
  if (const json* seed = find(doc, "seed")) {
    sim.seed = reader.unsigned_integer(*seed, "seed", "an integer from 0 to 18446744073709551615",
                                       0, std::numeric_limits<std::uint64_t>::max());
  }
  if (const json* duration = find(doc, "duration")) {
    sim.duration_s = reader.number(*duration, "duration", "a number > 0, s", positive);
  }
  if (const json* dt = find(doc, "dt")) {
    const std::string expected =
        "a number > 0 and <= duration (" + dump(json(sim.duration_s)) + "), s";
    sim.dt_s = reader.number(*dt, "dt", expected,
                             [&](double x) { return x > 0.0 && x <= sim.duration_s; });
  } else if (sim.dt_s > sim.duration_s) {
    reader.fail("duration", "a number >= dt (" + dump(json(sim.dt_s)) + "), s",
                *find(doc, "duration"));
  }
  if (!input_checks::step_count(sim.duration_s, sim.dt_s)) {
    reader.fail_text(
        find(doc, "dt") ? "dt" : "duration",
        "at most " + std::to_string(input_checks::kMaxSteps) + " steps (duration / dt)",
        "duration / dt = " + dump(json(sim.duration_s / sim.dt_s)));
  }

  const json* landmarks = find(doc, "landmarks");
  if (!landmarks) {
    reader.missing("landmarks",
                   "a list of [x, y] pairs or {\"id\", \"x\", \"y\", \"signature\"} objects; [] "
                   "for none");
  }
  sim.landmarks = read_landmarks(reader, *landmarks);

  const json* robot = find(doc, "robot");
  if (!robot) reader.missing("robot", "an object with at least speed and max_turn_rate");
  read_robot(reader, *robot, &sim.robot);

  const json* sensor = find(doc, "sensor");
  if (!sensor) reader.missing("sensor", "an object with max_range and noise_std");
  read_sensor(reader, *sensor, scenario.problem, scenario.filters, &sim.sensor, &sim.estimators);

  const json* path = find(doc, "path");
  if (!path) reader.missing("path", "an object with waypoints");
  read_path(reader, *path, &sim.path);

  if (const json* ukf = find(doc, "ukf")) {
    read_unscented(reader, *ukf, &scenario.unscented);
  }
  if (const json* particles = find(doc, "particles")) {
    read_particles(reader, *particles, &sim.estimators.particles);
  }
  if (const json* graph = find(doc, "graph")) {
    read_graph(reader, *graph, &sim.estimators.graph);
  }
  if (const json* render = find(doc, "render")) {
    read_render(reader, *render, &scenario.render);
  }
  return scenario;
}

Scenario load_scenario(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ScenarioError(path + ": expected a scenario file, found a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ScenarioError(path + ": expected a readable scenario file, found " +
                        std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw ScenarioError(path + ": expected a readable scenario file, found a read error");
  }
  return parse_scenario(text.str(), path);
}

}  // namespace slamlab
