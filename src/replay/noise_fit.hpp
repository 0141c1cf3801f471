#pragma once

#include "replay/replay_input.hpp"

namespace slamlab {

// Sensor and odometry noise measured against the truth of recorded data (README.md in
// this folder, "Noise defaults"): what `replay ... --fit-noise` prints.
struct NoiseFit {
  int sightings = 0;
  int range_outliers = 0;  // |range residual| > 1 m, left out of the fit
  double range_bias_m = 0.0, range_std_m = 0.0;
  double bearing_bias_rad = 0.0, bearing_std_rad = 0.0;
  double range_mad_std_m = 0.0, bearing_mad_std_rad = 0.0;  // 1.4826 MAD: robust to outliers
  int windows = 0;
  double window_s = 0.0;
  double median_step_s = 0.0;          // of the replay's event grid
  double distance_error_std_m = 0.0;   // per window, along the heading
  double heading_error_std_rad = 0.0;  // per window
  double v_std_mps = 0.0;              // white per-step noise giving that spread over a window
  double omega_std_radps = 0.0;
};

// Sensor: each sighting against the range and bearing the true pose (interpolated at its
// time) and the true landmark give. Odometry: the held commands integrated over windows of
// window_s from the true pose, against the true pose at the window's end.
NoiseFit fit_noise(const ReplayInput& input, double window_s = 1.0);

}  // namespace slamlab
