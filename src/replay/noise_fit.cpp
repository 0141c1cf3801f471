#include "replay/noise_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

#include "core/angles.hpp"
#include "core/motion_model.hpp"
#include "core/range_bearing.hpp"

namespace slamlab {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Robust spread: 1.4826 times the median absolute deviation (the std for a Gaussian,
// insensitive to the rare outliers).
double mad_std(std::vector<double> v) {
  const double m = median(v);
  for (double& x : v) x = std::abs(x - m);
  return 1.4826 * median(v);
}

double plain_std(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double sq = 0.0;
  for (double x : v) sq += (x - mean) * (x - mean);
  return std::sqrt(sq / static_cast<double>(v.size() - 1));
}

// The std of a std estimated from n Gaussian samples.
double std_se(double std, std::size_t n) {
  return n > 1 ? std / std::sqrt(2.0 * static_cast<double>(n - 1)) : 0.0;
}

// Least squares y ~ A x with the standard errors of x from the residual variance.
struct LeastSquares {
  Eigen::VectorXd x, se;
  Eigen::VectorXd residual;
};
LeastSquares least_squares(const Eigen::MatrixXd& A, const Eigen::VectorXd& y) {
  LeastSquares r;
  const Eigen::MatrixXd AtA = A.transpose() * A;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(AtA);
  r.x = ldlt.solve(A.transpose() * y);
  r.residual = y - A * r.x;
  const double dof = static_cast<double>(std::max<Eigen::Index>(1, A.rows() - A.cols()));
  const double var = r.residual.squaredNorm() / dof;
  r.se = (ldlt.solve(Eigen::MatrixXd::Identity(A.cols(), A.cols())).diagonal() * var).cwiseSqrt();
  return r;
}

bool has_truth(const ReplayInput& in) { return !in.truth.empty() && !in.controls.empty(); }

// The commands integrated over [t0, t1] (zero-order hold from the one in force at t0),
// either as the motion model's pose from `start` or, with pose == nullptr, as the commanded
// distance and turn. `c` is a cursor into controls, advanced monotonically.
struct Integrated {
  double distance_m = 0.0, turn_rad = 0.0;
  Pose2 pose = Pose2::Zero();
};
Integrated integrate(const std::vector<ControlEvent>& controls, std::size_t* c, double t0,
                     double t1, const Pose2& start) {
  while (*c + 1 < controls.size() && controls[*c + 1].t_s <= t0) ++*c;
  Integrated r;
  r.pose = start;
  double t = t0;
  std::size_t j = *c;
  while (t < t1) {
    const double next = j + 1 < controls.size() ? std::min(t1, controls[j + 1].t_s) : t1;
    if (next > t) {
      const Control& u = controls[j].u;
      r.distance_m += u.v_mps * (next - t);
      r.turn_rad += u.omega_radps * (next - t);
      r.pose = motion_step(r.pose, u, next - t);
    }
    t = next;
    if (j + 1 < controls.size() && controls[j + 1].t_s <= t) ++j;
  }
  return r;
}

// Window starts inside both the commands' and the truth's span.
template <typename F>
void for_each_window(const ReplayInput& in, double window_s, F&& f) {
  const double begin = std::max(in.controls.front().t_s, in.truth.front().t_s);
  const double end = std::min(in.controls.back().t_s, in.truth.back().t_s);
  std::size_t c = 0;
  for (int i = 0;; ++i) {
    const double t0 = begin + window_s * i;
    const double t1 = t0 + window_s;
    if (t1 > end) break;
    const std::optional<Pose2> p0 = interpolate_truth(in.truth, t0);
    const std::optional<Pose2> p1 = interpolate_truth(in.truth, t1);
    if (p0 && p1) f(*p0, *p1, integrate(in.controls, &c, t0, t1, *p0));
  }
}

// Commanded against true motion over windows: distance along the mean heading and turn.
struct MotionPairs {
  std::vector<double> commanded_m, true_m, commanded_rad, true_rad;
};
MotionPairs motion_pairs(const std::vector<ReplayInput>& inputs, double window_s) {
  MotionPairs m;
  for (const ReplayInput& in : inputs) {
    for_each_window(in, window_s, [&](const Pose2& p0, const Pose2& p1, const Integrated& c) {
      const double mid_heading = p0(2) + 0.5 * angle_diff(p1(2), p0(2));
      const Eigen::Vector2d along(std::cos(mid_heading), std::sin(mid_heading));
      m.commanded_m.push_back(c.distance_m);
      m.true_m.push_back((p1.head<2>() - p0.head<2>()).dot(along));
      m.commanded_rad.push_back(c.turn_rad);
      m.true_rad.push_back(angle_diff(p1(2), p0(2)));
    });
  }
  return m;
}

// y = scale x through the origin.
Estimate scale_through_origin(const std::vector<double>& x, const std::vector<double>& y,
                              double* rss = nullptr) {
  Eigen::Map<const Eigen::VectorXd> X(x.data(), static_cast<Eigen::Index>(x.size()));
  Eigen::Map<const Eigen::VectorXd> Y(y.data(), static_cast<Eigen::Index>(y.size()));
  const LeastSquares ls = least_squares(X, Y);
  if (rss) *rss = ls.residual.squaredNorm();
  return {ls.x(0), ls.se(0)};
}

std::vector<ReplayInput> with_calibration(const std::vector<ReplayInput>& inputs,
                                          const ReplayCalibration& c) {
  std::vector<ReplayInput> out;
  for (const ReplayInput& in : inputs) out.push_back(calibrated(in, c));
  return out;
}

// Sighting residuals against the truth, with the regressors of the range model.
struct SightingResiduals {
  std::vector<double> range_m, bearing_rad, true_range_m, true_bearing_rad;
  std::vector<double> t_s;
  std::vector<int> track;  // input index * 1000 + landmark id
};
SightingResiduals sighting_residuals(const std::vector<ReplayInput>& inputs) {
  SightingResiduals s;
  for (std::size_t n = 0; n < inputs.size(); ++n) {
    const ReplayInput& in = inputs[n];
    std::unordered_map<int, Eigen::Vector2d> map;
    for (const Landmark& l : in.landmarks) map[l.id] = Eigen::Vector2d(l.x_m, l.y_m);
    for (const SightingEvent& e : in.sightings) {
      auto lm = map.find(e.z.landmark_id);
      const std::optional<Pose2> pose = interpolate_truth(in.truth, e.t_s);
      if (lm == map.end() || !pose) continue;
      const Eigen::Vector2d z_hat = observe_landmark(*pose, lm->second);
      s.range_m.push_back(e.z.range_m - z_hat(0));
      s.bearing_rad.push_back(angle_diff(e.z.bearing_rad, z_hat(1)));
      s.true_range_m.push_back(z_hat(0));
      s.true_bearing_rad.push_back(z_hat(1));
      s.t_s.push_back(e.t_s);
      s.track.push_back(static_cast<int>(n) * 1000 + e.z.landmark_id);
    }
  }
  return s;
}

// Indices whose residual lies within k robust std of the median.
std::vector<std::size_t> inliers(const std::vector<double>& r, double k) {
  const double m = median(r), s = mad_std(r);
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (std::abs(r[i] - m) <= k * s) keep.push_back(i);
  return keep;
}

constexpr double kOutlierStds = 5.0;

// Pearson correlation of (x[i], x[j]) over the pairs.
double pair_correlation(const std::vector<double>& x,
                        const std::vector<std::pair<std::size_t, std::size_t>>& pairs) {
  if (pairs.size() < 2) return 0.0;
  double ma = 0.0, mb = 0.0;
  for (const auto& [i, j] : pairs) {
    ma += x[i];
    mb += x[j];
  }
  ma /= static_cast<double>(pairs.size());
  mb /= static_cast<double>(pairs.size());
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (const auto& [i, j] : pairs) {
    sab += (x[i] - ma) * (x[j] - mb);
    saa += (x[i] - ma) * (x[i] - ma);
    sbb += (x[j] - mb) * (x[j] - mb);
  }
  return saa > 0.0 && sbb > 0.0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

double ar1_std_inflation(double rho) {
  const double r = std::clamp(rho, 0.0, 0.99);
  return std::sqrt((1.0 + r) / (1.0 - r));
}

}  // namespace

double NoiseFit::range_std_inflation() const { return ar1_std_inflation(range_lag1_correlation); }
double NoiseFit::bearing_std_inflation() const {
  return ar1_std_inflation(bearing_lag1_correlation);
}

ReplayCalibration NoiseFit::calibration() const {
  ReplayCalibration c;
  c.command_delay_s = command_delay_s.value;
  c.v_scale = v_scale.value;
  c.omega_scale = omega_scale.value;
  c.sighting_delay_s = sighting_delay_s.value;
  c.range_bias_m = range_bias_m.value;
  c.range_scale = range_scale.value;
  c.range_off_axis_per_rad2 = range_off_axis_per_rad2.value;
  c.bearing_bias_rad = bearing_bias_rad.value;
  return c;
}

NoiseFit fit_noise(const std::vector<ReplayInput>& all_inputs, const NoiseFitOptions& options) {
  NoiseFit fit;
  fit.window_s = options.window_s;
  std::vector<ReplayInput> inputs;
  for (const ReplayInput& in : all_inputs)
    if (has_truth(in)) inputs.push_back(in);
  if (inputs.empty()) return fit;

  // Command delay: the shift of the command times that best explains the true turns over
  // windows (the turn is the motion most sensitive to it), by grid search.
  double best_rss = HUGE_VAL;
  const int command_steps =
      static_cast<int>(std::lround(options.max_command_delay_s / options.delay_step_s));
  for (int i = 0; i <= command_steps; ++i) {
    const double d = i * options.delay_step_s;
    ReplayCalibration shift;
    shift.command_delay_s = d;
    const MotionPairs m = motion_pairs(with_calibration(inputs, shift), options.scale_window_s);
    if (m.commanded_rad.empty()) continue;
    double rss = 0.0;
    scale_through_origin(m.commanded_rad, m.true_rad, &rss);
    if (rss < best_rss) {
      best_rss = rss;
      fit.command_delay_s = {d, options.delay_step_s};
    }
  }
  {
    ReplayCalibration shift;
    shift.command_delay_s = fit.command_delay_s.value;
    const MotionPairs m = motion_pairs(with_calibration(inputs, shift), options.scale_window_s);
    if (!m.commanded_m.empty()) {
      fit.v_scale = scale_through_origin(m.commanded_m, m.true_m);
      fit.omega_scale = scale_through_origin(m.commanded_rad, m.true_rad);
    }
  }

  // Sighting delay: the shift of the sighting times that makes the bearing residuals
  // tightest (a turning robot's bearings move fastest), by grid search.
  const SightingResiduals raw = sighting_residuals(inputs);
  fit.sightings = static_cast<int>(raw.range_m.size());
  if (raw.range_m.empty()) return fit;
  fit.raw_range_std_m = mad_std(raw.range_m);
  fit.raw_bearing_std_rad = mad_std(raw.bearing_rad);
  double best_spread = HUGE_VAL;
  const int sighting_steps =
      static_cast<int>(std::lround(options.max_sighting_delay_s / options.delay_step_s));
  for (int i = -sighting_steps; i <= sighting_steps; ++i) {
    const double d = i * options.delay_step_s;
    ReplayCalibration shift;
    shift.sighting_delay_s = d;
    const double spread = mad_std(sighting_residuals(with_calibration(inputs, shift)).bearing_rad);
    if (spread < best_spread) {
      best_spread = spread;
      fit.sighting_delay_s = {d, options.delay_step_s};
    }
  }
  ReplayCalibration shift;
  shift.sighting_delay_s = fit.sighting_delay_s.value;
  const SightingResiduals s = sighting_residuals(with_calibration(inputs, shift));

  // Bearing bias: the mean of the inliers.
  const std::vector<std::size_t> b_in = inliers(s.bearing_rad, kOutlierStds);
  fit.bearing_outliers = static_cast<int>(s.bearing_rad.size() - b_in.size());
  {
    std::vector<double> b;
    for (std::size_t i : b_in) b.push_back(s.bearing_rad[i]);
    double mean = 0.0;
    for (double x : b) mean += x;
    mean /= static_cast<double>(b.size());
    fit.bearing_bias_rad = {mean, plain_std(b) / std::sqrt(static_cast<double>(b.size()))};
    for (double& x : b) x -= mean;
    const double sd = mad_std(b);
    fit.bearing_std_rad = {sd, std_se(sd, b.size())};
  }

  // Range model: residual = a + s' r + c r b^2 (measured = a + r (1 + s' + c b^2)), by least
  // squares on the inliers of a first fit.
  auto range_fit = [&](const std::vector<std::size_t>& rows) {
    Eigen::MatrixXd A(static_cast<Eigen::Index>(rows.size()), 3);
    Eigen::VectorXd y(static_cast<Eigen::Index>(rows.size()));
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const std::size_t i = rows[k];
      const double r = s.true_range_m[i], b = s.true_bearing_rad[i];
      A.row(static_cast<Eigen::Index>(k)) << 1.0, r, r * b * b;
      y(static_cast<Eigen::Index>(k)) = s.range_m[i];
    }
    return least_squares(A, y);
  };
  const LeastSquares first = range_fit(inliers(s.range_m, kOutlierStds));
  std::vector<double> first_residual(s.range_m.size());
  for (std::size_t i = 0; i < s.range_m.size(); ++i) {
    const double r = s.true_range_m[i], b = s.true_bearing_rad[i];
    first_residual[i] = s.range_m[i] - (first.x(0) + first.x(1) * r + first.x(2) * r * b * b);
  }
  const std::vector<std::size_t> r_in = inliers(first_residual, kOutlierStds);
  fit.range_outliers = static_cast<int>(s.range_m.size() - r_in.size());
  const LeastSquares range = range_fit(r_in);
  fit.range_bias_m = {range.x(0), range.se(0)};
  fit.range_scale = {1.0 + range.x(1), range.se(1)};
  fit.range_off_axis_per_rad2 = {range.x(2), range.se(2)};
  {
    std::vector<double> res(range.residual.data(), range.residual.data() + range.residual.size());
    const double sd = mad_std(res);
    fit.range_std_m = {sd, std_se(sd, res.size())};
  }

  // Correlation of successive sightings of one landmark, among the inliers of both models.
  {
    std::vector<double> range_res(s.range_m.size(), 0.0);
    std::vector<char> ok(s.range_m.size(), 0);
    for (std::size_t k = 0; k < r_in.size(); ++k) {
      range_res[r_in[k]] = range.residual(static_cast<Eigen::Index>(k));
      ok[r_in[k]] = 1;
    }
    std::vector<char> b_ok(s.range_m.size(), 0);
    for (std::size_t i : b_in) b_ok[i] = 1;
    std::unordered_map<int, std::size_t> last;  // track -> index of its last sighting
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    for (std::size_t i = 0; i < s.range_m.size(); ++i) {
      if (!ok[i] || !b_ok[i]) continue;
      auto it = last.find(s.track[i]);
      if (it != last.end() && s.t_s[i] - s.t_s[it->second] <= options.max_lag_s)
        pairs.emplace_back(it->second, i);
      last[s.track[i]] = i;
    }
    fit.correlation_pairs = static_cast<int>(pairs.size());
    fit.range_lag1_correlation = pair_correlation(range_res, pairs);
    fit.bearing_lag1_correlation = pair_correlation(s.bearing_rad, pairs);

    // Every pair of one landmark's sightings up to the longest lag, by bin; and pairs of
    // different landmarks close in time. s is in input order, each input sorted by time.
    const std::vector<double> edges{0.0, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0};
    std::vector<std::vector<std::pair<std::size_t, std::size_t>>> binned(edges.size() - 1);
    std::vector<double> lag_sum(edges.size() - 1, 0.0);
    std::vector<std::pair<std::size_t, std::size_t>> cross;
    for (std::size_t i = 0; i < s.range_m.size(); ++i) {
      if (!ok[i] || !b_ok[i]) continue;
      for (std::size_t j = i + 1; j < s.range_m.size(); ++j) {
        if (s.track[j] / 1000 != s.track[i] / 1000) break;
        const double lag = s.t_s[j] - s.t_s[i];
        if (lag > edges.back()) break;
        if (!ok[j] || !b_ok[j]) continue;
        if (s.track[j] != s.track[i]) {
          if (lag <= 0.05) cross.emplace_back(i, j);
          continue;
        }
        const auto bin = static_cast<std::size_t>(
            std::upper_bound(edges.begin(), edges.end(), lag) - edges.begin() - 1);
        if (bin >= binned.size()) continue;
        binned[bin].emplace_back(i, j);
        lag_sum[bin] += lag;
      }
    }
    Eigen::MatrixXd A(0, 2);
    Eigen::VectorXd y(0);
    for (std::size_t b = 0; b < binned.size(); ++b) {
      NoiseFit::LagCorrelation lc;
      lc.lo_s = edges[b];
      lc.hi_s = edges[b + 1];
      lc.pairs = static_cast<int>(binned[b].size());
      if (lc.pairs < 20) continue;
      lc.mean_lag_s = lag_sum[b] / lc.pairs;
      lc.range = pair_correlation(range_res, binned[b]);
      lc.bearing = pair_correlation(s.bearing_rad, binned[b]);
      fit.lag_correlation.push_back(lc);
      for (double rho : {lc.range, lc.bearing}) {
        if (rho <= 0.05) continue;
        A.conservativeResize(A.rows() + 1, 2);
        y.conservativeResize(y.rows() + 1);
        A.row(A.rows() - 1) << 1.0, -lc.mean_lag_s;
        y(y.rows() - 1) = std::log(rho);
      }
    }
    if (A.rows() >= 3) {
      const LeastSquares ls = least_squares(A, y);
      if (ls.x(1) > 0.0) fit.bias_correlation_time_s = 1.0 / ls.x(1);
    }
    fit.cross_landmark_pairs = static_cast<int>(cross.size());
    fit.cross_landmark_range_correlation = pair_correlation(range_res, cross);
    fit.cross_landmark_bearing_correlation = pair_correlation(s.bearing_rad, cross);
  }

  // Odometry: the error of the calibrated commands over windows of each length.
  const std::vector<ReplayInput> cal = with_calibration(inputs, fit.calibration());
  std::vector<double> dts;
  for (const ReplayInput& in : cal) {
    std::vector<double> times;
    for (const ControlEvent& e : in.controls) times.push_back(e.t_s);
    for (const SightingEvent& e : in.sightings) times.push_back(e.t_s);
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());
    for (std::size_t i = 1; i < times.size(); ++i) dts.push_back(times[i] - times[i - 1]);
  }
  fit.median_step_s = median(dts);
  std::vector<double> windows = options.growth_windows_s;
  if (std::find(windows.begin(), windows.end(), options.window_s) == windows.end())
    windows.push_back(options.window_s);
  std::sort(windows.begin(), windows.end());
  for (double w : windows) {
    std::vector<double> distance_err, heading_err;
    for (const ReplayInput& in : cal) {
      for_each_window(in, w, [&](const Pose2& p0, const Pose2& p1, const Integrated& c) {
        const Eigen::Vector2d along(std::cos(p0(2)), std::sin(p0(2)));
        distance_err.push_back((p1.head<2>() - c.pose.head<2>()).dot(along));
        heading_err.push_back(angle_diff(p1(2), c.pose(2)));
      });
    }
    OdometryWindow ow;
    ow.window_s = w;
    ow.windows = static_cast<int>(distance_err.size());
    ow.distance_error_std_m = plain_std(distance_err);
    ow.heading_error_std_rad = plain_std(heading_err);
    fit.odometry.push_back(ow);
    if (w == options.window_s && fit.median_step_s > 0.0) {
      fit.v_std_mps = ow.distance_error_std_m / std::sqrt(w * fit.median_step_s);
      fit.omega_std_radps = ow.heading_error_std_rad / std::sqrt(w * fit.median_step_s);
    }
  }
  return fit;
}

MrclamNoiseDefaults noise_from_fit(const NoiseFit& fit, const MrclamNoiseDefaults& base,
                                   bool consider) {
  MrclamNoiseDefaults n = base;
  n.calibration = fit.calibration();
  n.range_std_m = fit.range_std_m.value * fit.range_std_inflation();
  n.bearing_std_rad = fit.bearing_std_rad.value * fit.bearing_std_inflation();
  if (consider) {
    const double rr = std::clamp(fit.range_lag1_correlation, 0.0, 0.99);
    const double rb = std::clamp(fit.bearing_lag1_correlation, 0.0, 0.99);
    n.consider = base.consider;
    n.consider.white_range_std_m = fit.range_std_m.value * std::sqrt(1.0 - rr);
    n.consider.white_bearing_std_rad = fit.bearing_std_rad.value * std::sqrt(1.0 - rb);
    n.consider.range_bias_std_m = fit.range_std_m.value * std::sqrt(rr);
    n.consider.bearing_bias_std_rad = fit.bearing_std_rad.value * std::sqrt(rb);
    n.consider.bias_correlation_time_s = fit.bias_correlation_time_s;
  } else {
    n.consider = ConsiderParams{};
  }
  n.v_std_mps = fit.v_std_mps;
  n.omega_std_radps = fit.omega_std_radps;
  return n;
}

}  // namespace slamlab
