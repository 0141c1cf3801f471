#include "replay/noise_fit.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

#include "core/angles.hpp"
#include "core/motion_model.hpp"
#include "core/range_bearing.hpp"
#include "replay/replay.hpp"

namespace slamlab {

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
  for (const SightingEvent& e : input.sightings) {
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
  for (const SightingEvent& e : input.sightings) times.push_back(e.t_s);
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
      const double next =
          j + 1 < input.controls.size() ? std::min(t1, input.controls[j + 1].t_s) : t1;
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
