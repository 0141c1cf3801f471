#include "app/scenario_setup.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "app/commands.hpp"
#include "core/estimator.hpp"
#include "results/results.hpp"

namespace slamlab {

Scenario load_with_overrides(const std::string& path, const std::vector<std::string>& filters,
                             const std::optional<std::uint64_t>& seed) {
  Scenario s = load_scenario(path);
  if (!filters.empty()) {
    const std::vector<std::string> known = estimator_names();
    std::vector<std::string> seen;
    for (const std::string& f : filters) {
      if (std::find(known.begin(), known.end(), f) == known.end()) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        throw UsageError("--filters: expected one of " + list + ", found '" + f + "'");
      }
      if (!filter_fits_problem(f, s.problem)) {
        throw UsageError("--filters: '" + f + "' does not solve " +
                         (s.problem == Problem::kSlam ? "slam" : "localization") + " (" + path +
                         " has mode " + (s.problem == Problem::kSlam ? "slam" : "localization") +
                         "; pf is localization only, fastslam1 and fastslam2 slam only)");
      }
      if (std::find(seen.begin(), seen.end(), f) != seen.end()) {
        throw UsageError("--filters: '" + f + "' is listed twice");
      }
      seen.push_back(f);
    }
    s.filters = filters;
  }
  if (seed) s.sim.seed = *seed;
  return s;
}

namespace {

std::string num(double v) { return format_double(v); }

std::string matrix_text(const Eigen::MatrixXd& m) {
  std::string out = "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    out += r ? "; " : "";
    for (Eigen::Index c = 0; c < m.cols(); ++c) out += (c ? ", " : "") + num(m(r, c));
  }
  return out + "]";
}

}  // namespace

std::vector<std::pair<std::string, std::string>> scenario_parameters(const Scenario& s) {
  const SimulationOptions& sim = s.sim;
  std::vector<std::pair<std::string, std::string>> rows;
  rows.emplace_back("problem", s.problem == Problem::kSlam ? "SLAM (unknown map)"
                                                          : "localization (known map)");
  std::string filters;
  for (const std::string& f : s.filters) filters += (filters.empty() ? "" : ", ") + f;
  rows.emplace_back("estimators", filters);
  rows.emplace_back("seed", std::to_string(sim.seed));
  rows.emplace_back("control period dt [s]", num(sim.dt_s));
  rows.emplace_back("duration limit [s]", num(sim.duration_s));
  std::string landmarks;
  for (const Landmark& l : sim.landmarks) {
    landmarks += (landmarks.empty() ? "" : ", ") + std::to_string(l.id) + ": (" + num(l.x_m) +
                 ", " + num(l.y_m) + ")";
  }
  rows.emplace_back("landmarks [m]", landmarks.empty() ? "none" : landmarks);
  const Pose2& p = sim.robot.initial_pose;
  rows.emplace_back("initial pose (x, y, theta) [m, m, rad]",
                    "(" + num(p(0)) + ", " + num(p(1)) + ", " + num(p(2)) + ")");
  rows.emplace_back("initial covariance Sigma_0", matrix_text(sim.robot.initial_cov));
  rows.emplace_back("speed v [m/s]", num(sim.robot.speed_mps));
  rows.emplace_back("max turn rate [rad/s]", num(sim.robot.max_turn_rate_radps));
  rows.emplace_back("control noise M (v, omega)", matrix_text(sim.robot.control_noise_cov));
  rows.emplace_back("process noise R (x, y, theta)", matrix_text(sim.robot.process_noise_cov));
  rows.emplace_back("sensor noise Q (range, bearing)", matrix_text(sim.sensor.noise_cov));
  rows.emplace_back("sensor max range [m]", num(sim.sensor.max_range_m));
  std::string path;
  for (const Eigen::Vector2d& w : sim.path.waypoints_m) {
    path += (path.empty() ? "" : ", ") + std::string("(") + num(w.x()) + ", " + num(w.y()) + ")";
  }
  rows.emplace_back("path waypoints [m]", path);
  rows.emplace_back("waypoint tolerance [m]", num(sim.path.tolerance_m));
  rows.emplace_back("loops", std::to_string(sim.path.loops));
  // Issue 6: what goes wrong in the sensor, and how the estimators associate.
  rows.emplace_back("detection probability", num(sim.sensor.detection_probability));
  rows.emplace_back("misidentification probability", num(sim.sensor.misidentification_probability));
  rows.emplace_back("clutter (false sightings per scan)", num(sim.sensor.clutter_rate));
  auto method_name = [](AssociationMethod m) {
    return m == AssociationMethod::kKnown ? "known" : m == AssociationMethod::kNearest ? "nearest" : "jcbb";
  };
  std::string association;
  for (const std::string& f : s.filters) {
    association += (association.empty() ? "" : ", ") + f + ": " + method_name(sim.estimators.method_for(f));
  }
  const AssociationParams& a = sim.estimators.association;
  rows.emplace_back("association", association + " (gates " + num(a.gate_probability) + ", new landmark " +
                                       num(a.new_landmark_probability) + ")");
  const bool particles = std::any_of(s.filters.begin(), s.filters.end(), [](const std::string& f) {
    return f == "pf" || f == "fastslam1" || f == "fastslam2";
  });
  if (particles) {
    rows.emplace_back("particles (count, resample below ESS fraction)",
                      "(" + std::to_string(sim.estimators.particles.count) + ", " +
                          num(sim.estimators.particles.resample_threshold) + ")");
  }
  rows.emplace_back("UKF (alpha, beta, kappa)", "(" + num(s.unscented.alpha) + ", " +
                                                    num(s.unscented.beta) + ", " +
                                                    num(s.unscented.kappa) + ")");
  return rows;
}

std::string output_dir_for(const Scenario& s, const std::string& requested) {
  return requested.empty() ? "out/" + s.name : requested;
}

}  // namespace slamlab
