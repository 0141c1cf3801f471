#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/estimator.hpp"
#include "core/unscented.hpp"
#include "sim/simulation.hpp"

namespace slamlab {

// How frames and figures are drawn (scenario key "render"); command-line options override.
struct RenderSettings {
  int width_px = 1280;
  int height_px = 720;
  int every_steps = 0;                 // 0: chosen from the run length (about 200 frames)
  double ellipse_sigma = 3.0;          // n-sigma of covariance ellipses
  double ellipse_magnification = 1.0;  // enlargement of the drawn ellipses, printed on the figure
  bool view3d = false;
};

// A scenario file turned into plain option structs. Only the loader knows the JSON format.
struct Scenario {
  std::string name;  // default: file name without .json
  std::string description;
  Problem problem = Problem::kSlam;
  std::vector<std::string> filters{"ekf"};
  SimulationOptions sim;  // seed, dt, duration, landmarks, robot, sensor, path
  UnscentedParams unscented;
  RenderSettings render;
  std::string source_path;  // the file it was read from
  std::string source_text;  // its text, for the report
};

// Thrown for any bad input: the message names the file, the key as a JSON path, what was
// expected and what was found, e.g.
//   scenarios/x.json: robot.control_noise_std[1]: expected a number >= 0, found -0.1
class ScenarioError : public std::runtime_error {
 public:
  // The message is made printable (control bytes and invalid UTF-8 escaped), so that a NUL
  // byte in a value cannot cut it short and the terminal shows what the file holds.
  explicit ScenarioError(const std::string& message);
};

Scenario load_scenario(const std::string& path);

// Which estimator solves which problem is in the registry (core/estimator_registry.hpp).
// The same from text; file_label is used in messages and for the default name.
Scenario parse_scenario(const std::string& json_text, const std::string& file_label);

}  // namespace slamlab
