#include "replay/replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <unordered_map>

#include "core/angles.hpp"
#include "core/gaussian_filter.hpp"
#include "core/motion_model.hpp"
#include "core/range_bearing.hpp"
#include "record/feed.hpp"
#include "replay/input_error.hpp"
#include "results/results.hpp"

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

ReplayOptions mrclam_replay_options(Problem problem, const MrclamNoiseDefaults& n) {
  ReplayOptions o;
  o.problem = problem;
  o.filters = problem == Problem::kSlam ? std::vector<std::string>{"ekf"}
                                        : std::vector<std::string>{"ekf", "ukf"};
  o.noise.control_cov = Eigen::Vector2d(n.v_std_mps * n.v_std_mps,
                                        n.omega_std_radps * n.omega_std_radps)
                            .asDiagonal();
  o.noise.process_cov =
      Eigen::Vector3d(n.process_std_m * n.process_std_m, n.process_std_m * n.process_std_m,
                      n.process_std_rad * n.process_std_rad)
          .asDiagonal();
  o.noise.sensor_cov = Eigen::Vector2d(n.range_std_m * n.range_std_m,
                                       n.bearing_std_rad * n.bearing_std_rad)
                           .asDiagonal();
  o.initial_cov = Eigen::Vector3d(n.initial_std_m * n.initial_std_m,
                                  n.initial_std_m * n.initial_std_m,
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
// The event loop

namespace {

std::string number_text(double v) { return format_double(v); }

template <typename Event>
bool sorted_by_time(const std::vector<Event>& events) {
  return std::is_sorted(events.begin(), events.end(),
                        [](const Event& a, const Event& b) { return a.t_s < b.t_s; });
}

}  // namespace

RunRecord replay_run(const ReplayInput& input, const ReplayOptions& options) {
  if (input.controls.empty()) {
    throw ReplayInputError(input.source_path, 0, "no control events to replay");
  }
  if (!sorted_by_time(input.controls) || !sorted_by_time(input.observations) ||
      !sorted_by_time(input.truth)) {
    throw std::invalid_argument("replay_run: events are not sorted by time");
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
  for (const ObservationEvent& e : input.observations)
    if (e.t_s > start && e.t_s <= end) times.push_back(e.t_s);
  times.push_back(end);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());

  RunRecord record;
  record.scenario_name = input.name;
  record.description = "Replay of " + input.source_path;
  record.mode = options.problem == Problem::kSlam ? "slam" : "localization";
  record.seed = 0;
  record.snapshot_every = std::max(1, options.snapshot_every);
  record.true_landmarks = input.landmarks;
  record.has_truth = has_truth;
  const std::size_t n = times.size();
  record.t_s = times;
  record.command.assign(n, Control{});
  record.scan.assign(n, Observations{});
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
  for (const ObservationEvent& e : input.observations) {
    if (e.t_s < start || e.t_s > end) {
      ++dropped;
      continue;
    }
    const auto k = static_cast<std::size_t>(
        std::lower_bound(times.begin(), times.end(), e.t_s) - times.begin());
    record.scan[k].push_back(e.z);
    ranges.push_back(e.z.range_m);
  }
  // The sensor's reach as drawn: the 99th percentile of the sighted ranges, since a few
  // outliers are off by metres (dataset README) and would draw a circle over the whole hall.
  if (!ranges.empty()) {
    const auto at = ranges.begin() + static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(ranges.size() - 1));
    std::nth_element(ranges.begin(), at, ranges.end());
    max_range = *at;
  }
  if (has_truth) {
    for (std::size_t k = 0; k < n; ++k) record.true_pose[k] = *interpolate_truth(input.truth, times[k]);
  }
  record.sensor_max_range_m = max_range;
  if (n > 1) {
    std::vector<double> dts;
    dts.reserve(n - 1);
    for (std::size_t k = 1; k < n; ++k) dts.push_back(times[k] - times[k - 1]);
    std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
    record.dt_s = dts[dts.size() / 2];
  }

  EstimatorSetup setup;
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

  std::vector<std::string> filters = options.filters;
  if (options.dead_reckoning && std::find(filters.begin(), filters.end(), "dr") == filters.end()) {
    filters.push_back("dr");
  }

  record.parameters = input.notes;
  auto param = [&](const std::string& label, const std::string& value) {
    record.parameters.emplace_back(label, value);
  };
  param("mode", record.mode);
  param("replayed span (s)", number_text(start) + " to " + number_text(end));
  param("steps (distinct event times)", std::to_string(n));
  param("sightings outside the span (dropped)", std::to_string(dropped));
  const NoiseModel& m = options.noise;
  param("control noise std v (m/s), omega (rad/s)",
        number_text(std::sqrt(m.control_cov(0, 0))) + ", " + number_text(std::sqrt(m.control_cov(1, 1))));
  param("process noise std x, y (m), theta (rad)",
        number_text(std::sqrt(m.process_cov(0, 0))) + ", " + number_text(std::sqrt(m.process_cov(1, 1))) +
            ", " + number_text(std::sqrt(m.process_cov(2, 2))));
  param("sensor noise std range (m), bearing (rad)",
        number_text(std::sqrt(m.sensor_cov(0, 0))) + ", " + number_text(std::sqrt(m.sensor_cov(1, 1))));
  param("gate probability", options.gate_probability > 0.0 ? number_text(options.gate_probability) : "off");

  const int total = static_cast<int>(filters.size());
  for (int f = 0; f < total; ++f) {
    const std::string& name = filters[static_cast<std::size_t>(f)];
    std::unique_ptr<Estimator> estimator = make_estimator(name, setup);
    if (!estimator) throw std::invalid_argument("unknown filter '" + name + "'");
    FilterTrack track;
    track.name = name;
    feed_estimator(estimator.get(), record, options.problem == Problem::kSlam,
                   options.snapshot_every, &track);
    if (const auto* g = dynamic_cast<const GaussianFilter*>(estimator.get());
        g && options.gate_probability > 0.0) {
      param(name + ": sightings gated out", std::to_string(g->gated_out_count()));
    }
    record.filters.push_back(std::move(track));
    if (options.progress) options.progress(f + 1, total);
  }
  return record;
}

// ---------------------------------------------------------------------------------------
// Scoring

Eigen::Vector2d RigidTransform2::apply(const Eigen::Vector2d& p) const {
  const double c = std::cos(rotation_rad), s = std::sin(rotation_rad);
  return Eigen::Vector2d(c * p.x() - s * p.y(), s * p.x() + c * p.y()) + translation_m;
}

std::optional<RigidTransform2> align_rigid_2d(const std::vector<Eigen::Vector2d>& from,
                                              const std::vector<Eigen::Vector2d>& to) {
  if (from.size() != to.size() || from.size() < 2) return std::nullopt;
  Eigen::Vector2d mean_from = Eigen::Vector2d::Zero(), mean_to = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    mean_from += from[i];
    mean_to += to[i];
  }
  mean_from /= static_cast<double>(from.size());
  mean_to /= static_cast<double>(to.size());
  // Umeyama (1991), eqs. 38-40 without scale: R maximizes trace(R^T Sigma_xy); in 2-D,
  // with a = from - mean, b = to - mean, the angle is atan2(sum a x b, sum a . b), which is
  // always a proper rotation (no reflection case).
  double cross = 0.0, dot = 0.0;
  for (std::size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector2d a = from[i] - mean_from, b = to[i] - mean_to;
    cross += a.x() * b.y() - a.y() * b.x();
    dot += a.dot(b);
  }
  RigidTransform2 t;
  t.rotation_rad = std::atan2(cross, dot);
  t.translation_m = mean_to - RigidTransform2{t.rotation_rad, Eigen::Vector2d::Zero()}.apply(mean_from);
  return t;
}

ReplayScores score_replay(const RunRecord& record, const FilterTrack& track) {
  ReplayScores s;
  s.metrics = compute_metrics(record, track);
  if (record.mode != "slam" || track.snapshots.empty() || !record.has_truth) return s;
  std::unordered_map<int, Eigen::Vector2d> truth;
  for (const Landmark& l : record.true_landmarks) truth[l.id] = Eigen::Vector2d(l.x_m, l.y_m);
  std::vector<Eigen::Vector2d> est, ref;
  for (const LandmarkEstimate& e : track.snapshots.back().landmarks) {
    if (auto it = truth.find(e.id); it != truth.end()) {
      est.push_back(e.mean_m);
      ref.push_back(it->second);
    }
  }
  s.alignment = align_rigid_2d(est, ref);
  if (!s.alignment) return s;
  double sq = 0.0;
  for (std::size_t i = 0; i < est.size(); ++i) sq += (s.alignment->apply(est[i]) - ref[i]).squaredNorm();
  s.landmark_rmse_aligned_m = std::sqrt(sq / static_cast<double>(est.size()));
  double pos_sq = 0.0;
  for (std::size_t k = 0; k < track.mean.size(); ++k) {
    pos_sq += (s.alignment->apply(track.mean[k].head<2>()) - record.true_pose[k].head<2>()).squaredNorm();
  }
  if (!track.mean.empty()) s.position_rmse_aligned_m = std::sqrt(pos_sq / static_cast<double>(track.mean.size()));
  return s;
}

std::string replay_metrics_json(const RunRecord& record, const std::vector<ReplayScores>& scores) {
  std::vector<FilterMetrics> metrics;
  for (const ReplayScores& s : scores) metrics.push_back(s.metrics);
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(metrics_json(record, metrics));
  j["source"] = record.description;
  j["has_truth"] = record.has_truth;
  for (const ReplayScores& s : scores) {
    nlohmann::ordered_json& f = j["filters"][s.metrics.name];
    auto number = [](const std::optional<double>& v) {
      return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
    };
    f["landmark_rmse_aligned_m"] = number(s.landmark_rmse_aligned_m);
    f["position_rmse_aligned_m"] = number(s.position_rmse_aligned_m);
    if (s.alignment) {
      f["alignment"] = {{"rotation_rad", s.alignment->rotation_rad},
                        {"translation_m", {s.alignment->translation_m.x(), s.alignment->translation_m.y()}}};
    }
  }
  return j.dump(2) + "\n";
}

void write_replay_results(const RunRecord& record, const std::vector<ReplayScores>& scores,
                          const std::string& out_dir) {
  std::vector<FilterMetrics> metrics;
  for (const ReplayScores& s : scores) metrics.push_back(s.metrics);
  const std::filesystem::path dir(out_dir);
  write_file_atomically((dir / "metrics.json").string(), replay_metrics_json(record, scores));
  write_file_atomically((dir / "landmarks.csv").string(), landmarks_csv(metrics));
  write_file_atomically((dir / "trajectory.csv").string(), trajectory_csv(record, metrics));
}

// ---------------------------------------------------------------------------------------
// Noise fit

namespace {

struct MeanStd {
  double mean = 0.0, std = 0.0;
};
MeanStd mean_std(const std::vector<double>& v) {
  MeanStd r;
  if (v.empty()) return r;
  for (double x : v) r.mean += x;
  r.mean /= static_cast<double>(v.size());
  double sq = 0.0;
  for (double x : v) sq += (x - r.mean) * (x - r.mean);
  r.std = v.size() > 1 ? std::sqrt(sq / static_cast<double>(v.size() - 1)) : 0.0;
  return r;
}

// Robust spread: 1.4826 times the median absolute deviation (the std for a Gaussian,
// insensitive to the rare outliers).
double mad_std(std::vector<double> v) {
  if (v.empty()) return 0.0;
  auto median = [](std::vector<double>* x) {
    std::nth_element(x->begin(), x->begin() + static_cast<long>(x->size() / 2), x->end());
    return (*x)[x->size() / 2];
  };
  const double m = median(&v);
  for (double& x : v) x = std::abs(x - m);
  return 1.4826 * median(&v);
}

}  // namespace

NoiseFit fit_noise(const ReplayInput& input, double window_s) {
  NoiseFit fit;
  fit.window_s = window_s;
  std::unordered_map<int, Eigen::Vector2d> map;
  for (const Landmark& l : input.landmarks) map[l.id] = Eigen::Vector2d(l.x_m, l.y_m);

  // Sensor: each sighting against the range and bearing the true pose (interpolated at
  // its time) and the true landmark give; ranges off by more than 1 m are outliers.
  std::vector<double> range_res, bearing_res;
  for (const ObservationEvent& e : input.observations) {
    auto lm = map.find(e.z.landmark_id);
    const std::optional<Pose2> pose = interpolate_truth(input.truth, e.t_s);
    if (lm == map.end() || !pose) continue;
    ++fit.sightings;
    const Eigen::Vector2d z_hat = observe_landmark(*pose, lm->second);
    const double dr = e.z.range_m - z_hat(0);
    if (std::abs(dr) > 1.0) {
      ++fit.range_outliers;
      continue;
    }
    range_res.push_back(dr);
    bearing_res.push_back(angle_diff(e.z.bearing_rad, z_hat(1)));
  }
  const MeanStd r = mean_std(range_res), b = mean_std(bearing_res);
  fit.range_bias_m = r.mean;
  fit.range_std_m = r.std;
  fit.bearing_bias_rad = b.mean;
  fit.bearing_std_rad = b.std;
  fit.range_mad_std_m = mad_std(range_res);
  fit.bearing_mad_std_rad = mad_std(bearing_res);

  // The replay's step: distinct event times.
  std::vector<double> times;
  for (const ControlEvent& e : input.controls) times.push_back(e.t_s);
  for (const ObservationEvent& e : input.observations) times.push_back(e.t_s);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  std::vector<double> dts;
  for (std::size_t i = 1; i < times.size(); ++i) dts.push_back(times[i] - times[i - 1]);
  if (!dts.empty()) {
    std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
    fit.median_step_s = dts[dts.size() / 2];
  }

  // Odometry: from the true pose at the start of each window, the commands (held) carry
  // the robot to a predicted pose at its end; the error along the true heading and in
  // heading, against the true pose there. A white per-step noise of std sigma on v over
  // steps dt adds W dt sigma^2 to the distance variance over a window W, hence
  // sigma = std(error) / sqrt(W dt) with the median step dt.
  std::vector<double> distance_err, heading_err;
  if (input.controls.empty() || input.truth.empty()) return fit;
  const double t_begin = std::max(input.controls.front().t_s, input.truth.front().t_s);
  const double t_end = std::min(input.controls.back().t_s, input.truth.back().t_s);
  std::size_t c = 0;
  for (double t0 = t_begin; t0 + window_s <= t_end; t0 += window_s) {
    const double t1 = t0 + window_s;
    const std::optional<Pose2> p0 = interpolate_truth(input.truth, t0);
    const std::optional<Pose2> p1 = interpolate_truth(input.truth, t1);
    if (!p0 || !p1) continue;
    while (c + 1 < input.controls.size() && input.controls[c + 1].t_s <= t0) ++c;
    Pose2 pose = *p0;
    double t = t0;
    std::size_t j = c;
    while (t < t1) {
      const double next = j + 1 < input.controls.size() ? std::min(t1, input.controls[j + 1].t_s) : t1;
      if (next > t) pose = motion_step(pose, input.controls[j].u, next - t);
      t = next;
      if (j + 1 < input.controls.size() && input.controls[j + 1].t_s <= t) ++j;
    }
    const Eigen::Vector2d heading(std::cos((*p0)(2)), std::sin((*p0)(2)));
    distance_err.push_back(((*p1).head<2>() - pose.head<2>()).dot(heading));
    heading_err.push_back(angle_diff((*p1)(2), pose(2)));
  }
  fit.windows = static_cast<int>(distance_err.size());
  fit.distance_error_std_m = mean_std(distance_err).std;
  fit.heading_error_std_rad = mean_std(heading_err).std;
  if (fit.median_step_s > 0.0) {
    fit.v_std_mps = fit.distance_error_std_m / std::sqrt(window_s * fit.median_step_s);
    fit.omega_std_radps = fit.heading_error_std_rad / std::sqrt(window_s * fit.median_step_s);
  }
  return fit;
}

}  // namespace slamlab
