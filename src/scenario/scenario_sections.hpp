#pragma once

// One reader per section of a scenario file, each beside its own key list; parse_scenario
// (scenario.cpp) calls them in the order of the file format. Every reader that takes an
// object checks its keys first, so a slip is reported before a value is read.

#include <string>
#include <vector>

#include "scenario/json_reader.hpp"
#include "scenario/scenario.hpp"

namespace slamlab::scenario_input {

// "landmarks": [x, y] pairs or {"id", "x", "y", "signature"} objects (landmark_sections.cpp).
std::vector<Landmark> read_landmarks(const JsonReader& reader, const json& list);
// "path" (landmark_sections.cpp).
void read_path(const JsonReader& reader, const json& path, PathOptions* out);
// "robot" (robot_section.cpp).
void read_robot(const JsonReader& reader, const json& robot, RobotOptions* out);
// "sensor": the sensor itself, how the estimators associate its sightings and what goes
// wrong in it (sensor_section.cpp).
void read_sensor(const JsonReader& reader, const json& sensor, Problem problem,
                 const std::vector<std::string>& filters, SensorOptions* sensor_out,
                 EstimatorOptions* estimators_out);
// "filters", "ukf", "particles": the estimators and their settings (estimator_sections.cpp).
std::vector<std::string> read_filters(const JsonReader& reader, const json& list, Problem problem);
void read_unscented(const JsonReader& reader, const json& ukf, UnscentedParams* out);
void read_particles(const JsonReader& reader, const json& particles, ParticleParams* out);
// The smoother's section: resolve_every, robust ("none", "huber", "cauchy"), robust_scale,
// max_iterations.
void read_graph(const JsonReader& reader, const json& graph, GraphParams* out);
// "render" (render_section.cpp).
void read_render(const JsonReader& reader, const json& render, RenderSettings* out);

}  // namespace slamlab::scenario_input
