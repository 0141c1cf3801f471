#include "replay/replay.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/angles.hpp"
#include "core/estimator_registry.hpp"
#include "io/input_checks.hpp"
#include "record/number_text.hpp"
#include "replay/input_error.hpp"

namespace slamlab {

// ---------------------------------------------------------------------------------------
// Noise defaults

MrclamNoiseDefaults mrclam_noise_defaults() {
  // Fitted on MRCLAM dataset 6, all five robots pooled, to 3 significant digits (README.md,
  // "Noise model": `slamlab fit mrclam DIR --robot all`, fit_noise and noise_from_fit).
  MrclamNoiseDefaults d;
  d.calibration.command_delay_s = 0.19;
  d.calibration.v_scale = 0.921;
  d.calibration.omega_scale = 0.881;
  d.calibration.sighting_delay_s = 0.04;
  d.calibration.range_bias_m = 0.0394;
  d.calibration.range_scale = 1.02;
  d.calibration.range_off_axis_per_rad2 = -0.451;
  d.calibration.bearing_bias_rad = -0.00218;
  // The residual white noise, the sensor's inflated for the correlation of successive
  // sightings of one landmark.
  d.range_std_m = 0.165;
  d.bearing_std_rad = 0.0156;
  d.v_std_mps = 0.152;
  d.omega_std_radps = 0.289;
  d.process_std_m = 1e-4;
  d.process_std_rad = 1e-4;
  d.initial_std_m = 0.01;
  d.initial_std_rad = 0.01;
  d.gate_probability = 0.999;
  return d;
}

std::vector<std::string> ReplayOptions::estimators() const {
  std::vector<std::string> names = filters;
  if (dead_reckoning && std::find(names.begin(), names.end(), "dr") == names.end()) {
    names.push_back("dr");
  }
  return names;
}

ReplayOptions mrclam_replay_options(Problem problem, const MrclamNoiseDefaults& n) {
  ReplayOptions o;
  o.problem = problem;
  o.filters = problem == Problem::kSlam ? std::vector<std::string>{"ekf"}
                                        : std::vector<std::string>{"ekf", "ukf"};
  o.noise.control_cov =
      Eigen::Vector2d(n.v_std_mps * n.v_std_mps, n.omega_std_radps * n.omega_std_radps)
          .asDiagonal();
  o.noise.process_cov =
      Eigen::Vector3d(n.process_std_m * n.process_std_m, n.process_std_m * n.process_std_m,
                      n.process_std_rad * n.process_std_rad)
          .asDiagonal();
  o.noise.sensor_cov =
      Eigen::Vector2d(n.range_std_m * n.range_std_m, n.bearing_std_rad * n.bearing_std_rad)
          .asDiagonal();
  o.initial_cov =
      Eigen::Vector3d(n.initial_std_m * n.initial_std_m, n.initial_std_m * n.initial_std_m,
                      n.initial_std_rad * n.initial_std_rad)
          .asDiagonal();
  o.gate_probability = n.gate_probability;
  o.calibration = n.calibration;
  o.consider = n.consider;
  return o;
}

ReplayOptions log_replay_options(const ReplayInput& log) {
  // What the log does not say falls back to the MRCLAM defaults: a differential-drive robot
  // with a camera, a starting point for a user's own robot.
  const Problem problem = log.problem.value_or(Problem::kLocalization);
  ReplayOptions o = mrclam_replay_options(problem, mrclam_noise_defaults());
  // The calibration is of MRCLAM's robots; a log's events are replayed as recorded.
  o.calibration = ReplayCalibration{};
  o.consider = ConsiderParams{};  // MRCLAM's landmarks and camera, not the log's
  if (log.noise) {
    o.noise = *log.noise;
    o.gate_probability = 0.0;  // a log with its own noise model replays as recorded
  }
  if (log.initial_cov) o.initial_cov = *log.initial_cov;
  if (log.unscented) o.unscented = *log.unscented;
  if (log.innovation_gate) {
    o.gate_probability = log.innovation_gate->probability;
    o.gate_reopen_after = log.innovation_gate->reopen_after;
  }
  if (log.association) o.association = *log.association;
  o.association_by_estimator = log.association_by_estimator;
  if (log.particles) o.particles = *log.particles;
  if (log.provisional) o.provisional = *log.provisional;
  if (!log.filters.empty()) {
    o.filters = log.filters;
    o.dead_reckoning = false;
  }
  return o;
}

// ---------------------------------------------------------------------------------------
// Calibration

bool ReplayCalibration::is_identity() const {
  return command_delay_s == 0.0 && v_scale == 1.0 && omega_scale == 1.0 &&
         sighting_delay_s == 0.0 && range_bias_m == 0.0 && range_scale == 1.0 &&
         range_off_axis_per_rad2 == 0.0 && bearing_bias_rad == 0.0;
}

ReplayInput calibrated(const ReplayInput& input, const ReplayCalibration& c) {
  ReplayInput out = input;
  // Constant shifts keep every list in time order.
  for (ControlEvent& e : out.controls) {
    e.t_s += c.command_delay_s;
    e.u.v_mps *= c.v_scale;
    e.u.omega_radps *= c.omega_scale;
  }
  if (out.end_s) *out.end_s += c.command_delay_s;
  for (SightingEvent& e : out.sightings) {
    e.t_s -= c.sighting_delay_s;
    e.z.bearing_rad = wrap_angle(e.z.bearing_rad - c.bearing_bias_rad);
    const double b = e.z.bearing_rad;
    e.z.range_m =
        (e.z.range_m - c.range_bias_m) / (c.range_scale + c.range_off_axis_per_rad2 * b * b);
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Truth

std::optional<Pose2> interpolate_truth(const std::vector<TruthSample>& truth, double t_s) {
  if (truth.empty() || t_s < truth.front().t_s || t_s > truth.back().t_s) return std::nullopt;
  auto after = std::lower_bound(truth.begin(), truth.end(), t_s,
                                [](const TruthSample& s, double t) { return s.t_s < t; });
  if (after->t_s == t_s) {
    Pose2 p = after->pose;
    p(2) = wrap_angle(p(2));
    return p;
  }
  const TruthSample& b = *after;
  const TruthSample& a = *std::prev(after);
  const double alpha = (t_s - a.t_s) / (b.t_s - a.t_s);
  Pose2 p;
  p.head<2>() = a.pose.head<2>() + alpha * (b.pose.head<2>() - a.pose.head<2>());
  // Unwrapped: b's heading taken on the shorter arc from a's; then wrapped.
  p(2) = wrap_angle(a.pose(2) + alpha * angle_diff(b.pose(2), a.pose(2)));
  return p;
}

// ---------------------------------------------------------------------------------------
// The event grid

namespace {

std::string number_text(double v) { return format_double(v); }

template <typename Event>
bool sorted_by_time(const std::vector<Event>& events) {
  return std::is_sorted(events.begin(), events.end(),
                        [](const Event& a, const Event& b) { return a.t_s < b.t_s; });
}

}  // namespace

RunInputs replay_inputs(const ReplayInput& recorded, const ReplayOptions& options) {
  std::optional<ReplayInput> corrected;
  if (!options.calibration.is_identity()) corrected = calibrated(recorded, options.calibration);
  const ReplayInput& input = corrected ? *corrected : recorded;
  if (input.controls.empty()) {
    throw ReplayInputError(input.source_path, 0, "no control events to replay");
  }
  if (!sorted_by_time(input.controls) || !sorted_by_time(input.sightings) ||
      !sorted_by_time(input.truth)) {
    throw std::invalid_argument("replay_inputs: events are not sorted by time");
  }
  const bool has_truth = !input.truth.empty();
  double start = input.controls.front().t_s;
  double end = input.end_s.value_or(input.controls.back().t_s);
  if (has_truth) {
    start = std::max(start, input.truth.front().t_s);
    end = std::min(end, input.truth.back().t_s);
  }
  if (!(end >= start)) {
    throw ReplayInputError(input.source_path, 0,
                           "the commands and the ground truth do not overlap in time");
  }

  // Step times: the start, every distinct event time inside (start, end], the end.
  std::vector<double> times{start};
  for (const ControlEvent& e : input.controls)
    if (e.t_s > start && e.t_s <= end) times.push_back(e.t_s);
  for (const SightingEvent& e : input.sightings)
    if (e.t_s > start && e.t_s <= end) times.push_back(e.t_s);
  times.push_back(end);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());

  RunInputs inputs;
  RunRecord& record = inputs.record;
  record.scenario_name = input.name;
  if (!input.title.empty())
    record.title = input.title + (options.problem == Problem::kSlam ? ", SLAM" : ", localization");
  record.description = "Replay of " + input.source_path;
  record.seed = input.seed.value_or(0);
  record.true_landmarks = input.landmarks;
  record.waypoints_m = input.waypoints_m;
  record.has_truth = has_truth;
  const std::size_t n = times.size();
  if (n > input_checks::kMaxSteps + 1) {
    throw ReplayInputError(input.source_path, 0,
                           "expected at most " + std::to_string(input_checks::kMaxSteps) +
                               " steps (distinct event times), found " + std::to_string(n - 1));
  }
  record.t_s = times;
  record.command.assign(n, Control{});
  record.scan.assign(n, Scan{});
  record.true_pose.assign(n, Pose2::Zero());

  // Zero-order hold: step k's command is the last one issued at or before t_{k-1}.
  std::size_t c = 0;
  for (std::size_t k = 1; k < n; ++k) {
    while (c + 1 < input.controls.size() && input.controls[c + 1].t_s <= times[k - 1]) ++c;
    record.command[k] = input.controls[c].u;
  }
  // Each sighting at its own step: times holds every sighting time of the span.
  int dropped = 0;
  double max_range = 0.0;
  std::vector<double> ranges;
  const bool sightings_truth =
      !input.sightings.empty() &&
      std::all_of(input.sightings.begin(), input.sightings.end(),
                  [](const SightingEvent& e) { return e.truth.has_value(); });
  if (sightings_truth) record.scan_truth.assign(n, {});
  for (const SightingEvent& e : input.sightings) {
    if (e.t_s < start || e.t_s > end) {
      ++dropped;
      continue;
    }
    const auto k = static_cast<std::size_t>(std::lower_bound(times.begin(), times.end(), e.t_s) -
                                            times.begin());
    record.scan[k].push_back(e.z);
    if (sightings_truth) record.scan_truth[k].push_back(*e.truth);
    ranges.push_back(e.z.range_m);
  }
  // The sensor's reach (drawn, and the association's reach by default): the 99th percentile
  // of the sighted ranges, since a few outliers are off by metres (dataset README) and would
  // draw a circle over the whole hall.
  if (!ranges.empty()) {
    const auto at =
        ranges.begin() + static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(ranges.size() - 1));
    std::nth_element(ranges.begin(), at, ranges.end());
    max_range = *at;
  }
  if (has_truth) {
    for (std::size_t k = 0; k < n; ++k)
      record.true_pose[k] = *interpolate_truth(input.truth, times[k]);
  }
  for (const PositionFix& f : input.position_fixes)
    if (f.t_s >= start && f.t_s <= end) record.reference_fixes.push_back(f);
  record.sensor_max_range_m = input.sensor_max_range_m.value_or(max_range);
  if (input.dt_s) {
    record.dt_s = *input.dt_s;
  } else if (n > 1) {
    std::vector<double> dts;
    dts.reserve(n - 1);
    for (std::size_t k = 1; k < n; ++k) dts.push_back(times[k] - times[k - 1]);
    std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
    record.dt_s = dts[dts.size() / 2];
  }

  EstimatorSetup& setup = inputs.setup;
  setup.problem = options.problem;
  setup.initial_pose = input.initial_pose ? *input.initial_pose
                       : has_truth        ? record.true_pose[0]
                                          : Pose2::Zero();
  setup.initial_cov = options.initial_cov;
  setup.noise = options.noise;
  if (input.motion) setup.motion = input.motion;
  if (options.problem == Problem::kLocalization) setup.known_map = input.landmarks;
  setup.unscented = options.unscented;
  setup.innovation_gate.probability = options.gate_probability;
  setup.innovation_gate.reopen_after = options.gate_reopen_after;
  setup.association = options.association;
  setup.particles = options.particles;
  setup.provisional = options.provisional;
  if (options.problem == Problem::kLocalization) setup.consider = options.consider;
  inputs.association_by_estimator = options.association_by_estimator;

  record.parameters = input.notes;
  auto param = [&](const std::string& label, const std::string& value) {
    record.parameters.emplace_back(label, value);
  };
  param("mode", problem_name(options.problem));
  param("replayed span (s)", number_text(start) + " to " + number_text(end));
  param("steps (distinct event times)", std::to_string(n));
  param("sightings outside the span (dropped)", std::to_string(dropped));
  const NoiseModel& m = options.noise;
  const bool car = setup.motion->name() == "car";
  param(car ? "control noise std speed (m/s), steering (rad)"
            : "control noise std v (m/s), omega (rad/s)",
        number_text(std::sqrt(m.control_cov(0, 0))) + ", " +
            number_text(std::sqrt(m.control_cov(1, 1))));
  param("process noise std x, y (m), theta (rad)",
        number_text(std::sqrt(m.process_cov(0, 0))) + ", " +
            number_text(std::sqrt(m.process_cov(1, 1))) + ", " +
            number_text(std::sqrt(m.process_cov(2, 2))));
  param("sensor noise std range (m), bearing (rad)",
        number_text(std::sqrt(m.sensor_cov(0, 0))) + ", " +
            number_text(std::sqrt(m.sensor_cov(1, 1))));
  param("gate probability",
        options.gate_probability > 0.0 ? number_text(options.gate_probability) : "off");
  const ConsiderParams& con = setup.consider;
  if (con.enabled()) {
    param(
        "consider (ekf, ukf): landmark position std (m), range bias std (m), bearing bias "
        "std (rad), bias correlation time (s)",
        number_text(con.landmark_position_std_m) + ", " + number_text(con.range_bias_std_m) + ", " +
            number_text(con.bearing_bias_std_rad) + ", " +
            number_text(con.bias_correlation_time_s));
    param("consider (ekf, ukf): white sensor noise std range (m), bearing (rad)",
          number_text(con.white_range_std_m) + ", " + number_text(con.white_bearing_std_rad));
  }
  const ReplayCalibration& cal = options.calibration;
  if (!cal.is_identity()) {
    param("command delay (s), v scale, omega scale", number_text(cal.command_delay_s) + ", " +
                                                         number_text(cal.v_scale) + ", " +
                                                         number_text(cal.omega_scale));
    param("sighting delay (s), bearing bias (rad)",
          number_text(cal.sighting_delay_s) + ", " + number_text(cal.bearing_bias_rad));
    param("range bias (m), scale, off-axis (1/rad^2)",
          number_text(cal.range_bias_m) + ", " + number_text(cal.range_scale) + ", " +
              number_text(cal.range_off_axis_per_rad2));
  }
  return inputs;
}

}  // namespace slamlab
