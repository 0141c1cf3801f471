#include "app/scenario_setup.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "app/commands.hpp"
#include "app/outputs.hpp"
#include "core/estimator_registry.hpp"
#include "results/results.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"

namespace slamlab {
namespace {

std::string and_list(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    out += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
  }
  return out;
}

// "pf is localization only, fastslam1 and fastslam2 slam only", from the registry.
std::string single_problem_estimators() {
  std::string out;
  for (const Problem problem : {Problem::kLocalization, Problem::kSlam}) {
    std::vector<std::string> only;
    for (const EstimatorInfo& info : estimator_registry()) {
      if (info.problems == std::vector<Problem>{problem}) only.push_back(info.name);
    }
    if (only.empty()) continue;
    const char* verb = !out.empty() ? " " : only.size() == 1 ? " is " : " are ";
    out += (out.empty() ? "" : ", ") + and_list(only) + verb + problem_name(problem) + " only";
  }
  return out;
}

}  // namespace

Scenario load_with_overrides(const std::string& path, const std::vector<std::string>& filters,
                             const std::optional<std::uint64_t>& seed) {
  Scenario s = load_scenario(path);
  apply_overrides(&s, filters, seed);
  return s;
}

void apply_overrides(Scenario* scenario, const std::vector<std::string>& filters,
                     const std::optional<std::uint64_t>& seed, const std::string& filters_key) {
  Scenario& s = *scenario;
  const std::string& path = s.source_path;
  if (!filters.empty()) {
    const std::vector<std::string> known = estimator_names();
    std::vector<std::string> seen;
    for (const std::string& f : filters) {
      if (std::find(known.begin(), known.end(), f) == known.end()) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        throw UsageError(filters_key + ": expected one of " + list + ", found '" + f + "'");
      }
      if (!estimator_solves(f, s.problem)) {
        throw UsageError(filters_key + ": '" + f + "' does not solve " + problem_name(s.problem) +
                         " (" + path + " has mode " + problem_name(s.problem) + "; " +
                         single_problem_estimators() + ")");
      }
      if (std::find(seen.begin(), seen.end(), f) != seen.end()) {
        throw UsageError(filters_key + ": '" + f + "' is listed twice");
      }
      seen.push_back(f);
    }
    s.filters = filters;
  }
  if (seed) s.sim.seed = *seed;
}

namespace {

std::string num(double v) { return format_double(v); }

// A covariance as the reader wrote it: the scenario gives standard deviations, so a diagonal
// one is shown as their squares ("diag(0.05^2, 0.01^2)"), not as 0.0025000000000000005.
std::string matrix_text(const Eigen::MatrixXd& m) {
  if (m.rows() == m.cols() && m.isDiagonal(0.0)) {
    std::string out = "diag(";
    for (Eigen::Index i = 0; i < m.rows(); ++i) out += (i ? ", " : "") + format_variance(m(i, i));
    return out + ")";
  }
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
  rows.emplace_back(
      "problem", s.problem == Problem::kSlam ? "SLAM (unknown map)" : "localization (known map)");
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
  // What goes wrong in the sensor, and how the estimators associate.
  rows.emplace_back("detection probability", num(sim.sensor.detection_probability));
  rows.emplace_back("misidentification probability", num(sim.sensor.misidentification_probability));
  rows.emplace_back("clutter (false sightings per scan)", num(sim.sensor.clutter_rate));
  std::string association;
  for (const std::string& f : s.filters) {
    association += (association.empty() ? "" : ", ") + f + ": " +
                   association_method_name(sim.estimators.method_for(f));
  }
  const AssociationParams& a = sim.estimators.association;
  rows.emplace_back("association", association + " (gates " + num(a.pairing_gate_probability) +
                                       ", new landmark " + num(a.new_landmark_probability) + ")");
  const ProvisionalParams& pr = sim.estimators.provisional;
  if (pr.enabled()) {
    rows.emplace_back(
        "tentative landmarks (confirm sightings, window [s])",
        "(" + std::to_string(pr.confirm_sightings) + ", " + num(pr.confirm_window_s) + ")");
  }
  // The particle settings only where an estimator of the run reads them.
  const bool particles = std::any_of(s.filters.begin(), s.filters.end(), [](const std::string& f) {
    const EstimatorInfo* info = find_estimator(f);
    return info && info->reads(EstimatorSetting::kParticles);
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

RunRecord simulate_and_estimate(const Scenario& s, int every_steps,
                                const std::function<void(int done, int total)>& progress,
                                int* snapshot_every) {
  RunRecord record;
  {
    // The simulation's own copy of the steps is freed once the record holds them.
    const SimulatedRun sim = simulate(s.sim);
    FilterRunOptions options;
    options.problem = s.problem;
    options.filters = s.filters;
    options.unscented = s.unscented;
    options.snapshot_every = frame_interval(static_cast<int>(sim.steps.size()), every_steps);
    options.progress = progress;
    *snapshot_every = options.snapshot_every;
    record = run_filters(s.sim, sim, options);
  }
  record.scenario_name = s.name;
  record.description = s.description;
  // The scenario's rows first, then what the estimators reported (the smoother's final solve).
  std::vector<std::pair<std::string, std::string>> reported = std::move(record.parameters);
  record.parameters = scenario_parameters(s);
  for (auto& row : reported) record.parameters.push_back(std::move(row));
  return record;
}

}  // namespace slamlab
