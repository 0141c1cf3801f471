#pragma once

#include <vector>

#include "replay/replay.hpp"
#include "replay/replay_input.hpp"

namespace slamlab {

// A fitted value and its standard error.
struct Estimate {
  double value = 0.0;
  double se = 0.0;
};

// The error growth of the calibrated odometry over windows of one length: the spread of
// the distance (along the heading) and heading errors of the commands integrated from the
// true pose, against the true pose at the window's end.
struct OdometryWindow {
  double window_s = 0.0;
  int windows = 0;
  double distance_error_std_m = 0.0;
  double heading_error_std_rad = 0.0;
};

// What fit_noise measured against the truth of recorded data (README.md in this folder,
// "Noise model"), pooled over the inputs it was given.
struct NoiseFit {
  int sightings = 0;
  int range_outliers = 0;  // residual beyond 5 robust std of the range model: left out
  int bearing_outliers = 0;
  // Systematic errors (the calibration a replay takes out of the events).
  Estimate command_delay_s;  // grid search; se: the grid's step
  Estimate v_scale, omega_scale;
  Estimate sighting_delay_s;  // grid search; se: the grid's step
  Estimate range_bias_m, range_scale, range_off_axis_per_rad2, bearing_bias_rad;
  // What is left once they are taken out: white noise of the sensor, and the spread of the
  // odometry over windows.
  Estimate range_std_m, bearing_std_rad;  // 1.4826 MAD of the residuals
  double raw_range_std_m = 0.0;           // 1.4826 MAD before the calibration
  double raw_bearing_std_rad = 0.0;
  // Correlation of the residuals of successive sightings of one landmark (at most
  // max_lag_s apart): errors that persist, which a filter averaging them must not take as
  // independent. As AR(1) noise, the long-run variance of a mean is (1 + rho) / (1 - rho)
  // times the white one: the filter's std is inflated by the root of that.
  double range_lag1_correlation = 0.0, bearing_lag1_correlation = 0.0;
  int correlation_pairs = 0;
  // The same over longer lags (pairs of sightings of one landmark, lag in (lo, hi]), from
  // which the bias's correlation time: rho(lag) = rho_0 exp(-lag / tau), least squares on
  // log rho over the bins with rho > 0.05, range and bearing together.
  struct LagCorrelation {
    double lo_s = 0.0, hi_s = 0.0, mean_lag_s = 0.0;
    int pairs = 0;
    double range = 0.0, bearing = 0.0;
  };
  std::vector<LagCorrelation> lag_correlation;
  double bias_correlation_time_s = 0.0;  // 0: not measurable (no decay seen)
  // Residuals of different landmarks at most 0.05 s apart: an error the robot (its pose
  // truth, its camera) shares over landmarks rather than one landmark's own.
  double cross_landmark_range_correlation = 0.0, cross_landmark_bearing_correlation = 0.0;
  int cross_landmark_pairs = 0;
  double range_std_inflation() const;
  double bearing_std_inflation() const;
  double median_step_s = 0.0;  // of the replay's event grid
  std::vector<OdometryWindow> odometry;
  // White per-step noise that gives the spread over the window of `window_s`:
  // sigma = std(error) / sqrt(window_s * median_step_s).
  double window_s = 0.0;
  double v_std_mps = 0.0;
  double omega_std_radps = 0.0;

  ReplayCalibration calibration() const;
};

struct NoiseFitOptions {
  // The window the command delay and the speed scales are fitted over: short, so that the
  // chord of a turning robot is its arc and its turn stays within +-pi.
  double scale_window_s = 0.25;
  // The odometry window the per-step noise is taken from: the speed
  // error is correlated in time (its variance grows faster than the window), so white
  // per-step noise matched over a few seconds, the gaps between fixes, is what a filter needs.
  double window_s = 4.0;
  std::vector<double> growth_windows_s{0.25, 0.5, 1.0, 2.0, 4.0, 8.0};
  double max_command_delay_s = 0.5;
  double max_sighting_delay_s = 0.2;  // searched in [-max, max]
  double delay_step_s = 0.01;
  double max_lag_s = 0.5;  // successive sightings of one landmark, for the correlation
};

// Sensor: each sighting against the range and bearing the true pose (interpolated at its
// time less the sighting delay) and the true landmark give; the range model and the
// bearing bias by least squares. Odometry: the command delay that best explains the true
// heading changes over windows, the speed scales by least squares through the origin,
// then the spread of the calibrated commands' error over windows. Inputs without truth
// add nothing.
NoiseFit fit_noise(const std::vector<ReplayInput>& inputs, const NoiseFitOptions& options = {});

// The replay's noise parameters from a fit: calibration, sensor std (inflated for the
// correlation), per-step odometry std;
// the rest (process noise, initial std, gate) from `base`.
// With `consider`, for the EKF and UKF in localization: the sensor's std split into white
// noise, std sqrt(1 - rho) sigma, and a per-landmark bias kept as a Schmidt consider
// parameter (ConsiderParams), std sqrt(rho) sigma with the fitted correlation time; the
// other estimators (SLAM, PF) keep the inflated white std.
MrclamNoiseDefaults noise_from_fit(const NoiseFit& fit, const MrclamNoiseDefaults& base,
                                   bool consider = false);

}  // namespace slamlab
