#include "replay/replay.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/angles.hpp"
#include "record/number_text.hpp"
#include "replay/input_error.hpp"

namespace slamlab {

// ---------------------------------------------------------------------------------------
// Noise defaults

MrclamNoiseDefaults mrclam_noise_defaults() {
  // Fitted on MRCLAM dataset 6, all five robots pooled (README.md, "Noise defaults"; the
  // fit is fit_noise, printed by `slamlab replay mrclam DIR --robot all --fit-noise`).
  MrclamNoiseDefaults d;
  d.range_std_m = 0.13;
  d.bearing_std_rad = 0.009;
  d.v_std_mps = 0.02;
  d.omega_std_radps = 0.05;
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
  return o;
}

ReplayOptions log_replay_options(const ReplayInput& log) {
  // What the log does not say falls back to the MRCLAM defaults: a differential-drive robot
  // with a camera, a starting point for a user's own robot.
  const Problem problem = log.problem.value_or(Problem::kLocalization);
  ReplayOptions o = mrclam_replay_options(problem, mrclam_noise_defaults());
  if (log.noise) {
    o.noise = *log.noise;
    o.gate_probability = 0.0;  // a log with its own noise model replays as recorded
  }
  if (log.initial_cov) o.initial_cov = *log.initial_cov;
  if (log.unscented) o.unscented = *log.unscented;
  return o;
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

RunInputs replay_inputs(const ReplayInput& input, const ReplayOptions& options) {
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
  record.has_truth = has_truth;
  const std::size_t n = times.size();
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
  for (const SightingEvent& e : input.sightings) {
    if (e.t_s < start || e.t_s > end) {
      ++dropped;
      continue;
    }
    const auto k = static_cast<std::size_t>(std::lower_bound(times.begin(), times.end(), e.t_s) -
                                            times.begin());
    record.scan[k].push_back(e.z);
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
  record.sensor_max_range_m = max_range;
  if (n > 1) {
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
  if (options.problem == Problem::kLocalization) setup.known_map = input.landmarks;
  setup.unscented = options.unscented;
  setup.innovation_gate.probability = options.gate_probability;
  setup.innovation_gate.reopen_after = options.gate_reopen_after;

  record.parameters = input.notes;
  auto param = [&](const std::string& label, const std::string& value) {
    record.parameters.emplace_back(label, value);
  };
  param("mode", options.problem == Problem::kSlam ? "slam" : "localization");
  param("replayed span (s)", number_text(start) + " to " + number_text(end));
  param("steps (distinct event times)", std::to_string(n));
  param("sightings outside the span (dropped)", std::to_string(dropped));
  const NoiseModel& m = options.noise;
  param("control noise std v (m/s), omega (rad/s)",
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
  return inputs;
}

}  // namespace slamlab
