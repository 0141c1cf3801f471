#pragma once

namespace slamlab {

// Errors of known-map localization that persist from one sighting to the next, kept as
// Schmidt-Kalman "consider" parameters (src/core/consider.hpp): per landmark of the known
// map, the error of its surveyed position and a bias of the range and the bearing it reads
// as. Their covariance and cross covariance with the pose are carried; they are never
// estimated. All zero (the default): off, the filters are unchanged bit for bit.
struct ConsiderParams {
  double landmark_position_std_m = 0.0;  // each coordinate of each known landmark
  double range_bias_std_m = 0.0;         // per landmark, stationary std
  double bearing_bias_std_rad = 0.0;     // per landmark, stationary std
  // The biases are first-order Gauss-Markov with this correlation time; 0: constant.
  double bias_correlation_time_s = 0.0;
  // The white sensor noise the filters with the consider block are told instead of
  // NoiseModel::sensor_cov, which stays what the other estimators take (e.g. inflated for
  // the same persistent errors); 0: NoiseModel's.
  double white_range_std_m = 0.0;
  double white_bearing_std_rad = 0.0;

  bool enabled() const {
    return landmark_position_std_m > 0.0 || range_bias_std_m > 0.0 || bearing_bias_std_rad > 0.0;
  }
};

}  // namespace slamlab
