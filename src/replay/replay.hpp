#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/estimator.hpp"
#include "record/run_loop.hpp"
#include "replay/replay_input.hpp"

namespace slamlab {

// Systematic errors of recorded data, taken out of the events before the replay (README.md
// in this folder, "Noise model"). The default changes nothing.
struct ReplayCalibration {
  double command_delay_s = 0.0;   // a command moves the robot this long after its stamp
  double v_scale = 1.0;           // true forward speed per commanded
  double omega_scale = 1.0;       // true turn rate per commanded
  double sighting_delay_s = 0.0;  // a sighting was taken this long before its stamp
  // Measured range = range_bias_m + r (range_scale + range_off_axis_per_rad2 b^2) for a
  // landmark at true range r and bearing b: a camera whose range shrinks off its axis.
  double range_bias_m = 0.0;
  double range_scale = 1.0;
  double range_off_axis_per_rad2 = 0.0;
  double bearing_bias_rad = 0.0;  // measured minus true bearing

  bool is_identity() const;
};

// The events as the calibration says they happened: command times later by the delay and
// their speeds scaled, sighting times earlier by theirs, the bearing bias subtracted and the
// range model inverted.
ReplayInput calibrated(const ReplayInput& input, const ReplayCalibration& calibration);

struct ReplayOptions {
  Problem problem = Problem::kLocalization;
  std::vector<std::string> filters{"ekf", "ukf"};
  // Dead reckoning ("dr") runs beside the filters as one more track, the baseline every
  // figure and table compares with, unless it is listed already or this is false.
  bool dead_reckoning = true;
  NoiseModel noise;
  Eigen::Matrix3d initial_cov = Eigen::Matrix3d::Zero();
  UnscentedParams unscented;
  double gate_probability = 0.0;  // EstimatorSetup::innovation_gate.probability
  int gate_reopen_after = 5;      // EstimatorSetup::innovation_gate.reopen_after
  ReplayCalibration calibration;
  // Data association (known identities by default: a replay trusts the sensor's ids),
  // per named estimator as association_by_estimator says, and the particle settings.
  AssociationParams association;
  std::vector<std::pair<std::string, AssociationMethod>> association_by_estimator;
  ParticleParams particles;
  ProvisionalParams provisional;
  ConsiderParams consider;  // EstimatorSetup::consider (localization, ekf and ukf)

  // The estimators to run: filters, then "dr" when dead_reckoning asks for it.
  std::vector<std::string> estimators() const;
};

// Noise defaults fitted to MRCLAM dataset 6 against its ground truth (how: README.md in
// this folder, "Noise defaults"; reproduce with `slamlab replay mrclam DIR --robot all
// --fit-noise`).
struct MrclamNoiseDefaults {
  double range_std_m = 0.0;
  double bearing_std_rad = 0.0;
  double v_std_mps = 0.0;        // per control step, white
  double omega_std_radps = 0.0;  // per control step, white
  double process_std_m = 0.0;    // additive on x and y per step
  double process_std_rad = 0.0;  // additive on theta per step
  double initial_std_m = 0.0;
  double initial_std_rad = 0.0;
  double gate_probability = 0.0;
  ReplayCalibration calibration;
  // Per-landmark errors that persist (Schmidt consider parameters): off when all zero.
  ConsiderParams consider;
};
MrclamNoiseDefaults mrclam_noise_defaults();
ReplayOptions mrclam_replay_options(Problem problem, const MrclamNoiseDefaults& noise);

// What a slamlab log says about its own run (mode, estimators, noise, initial covariance,
// unscented, gate, association and particle settings), so that its replay reproduces the
// run; the caller may override any field afterwards. A log that lists its estimators
// replays exactly those (no dead-reckoning track added).
ReplayOptions log_replay_options(const ReplayInput& log);

// The true pose at t: linear interpolation between the Vicon samples around t, the heading
// along the shorter arc (unwrapped, then wrapped). Empty outside the truth's time span.
std::optional<Pose2> interpolate_truth(const std::vector<TruthSample>& truth, double t_s);

// The run loop's inputs from the recorded events, event by event: the step times are the
// start, every distinct command time and sighting time, and the end; from one step to the
// next each estimator predicts with the command in force (the last one issued at or before
// the earlier step: zero-order hold) over the time between them (never 0: equal times are
// one step), then updates with the sightings taken at the later step, so each sighting is
// applied at its own time. The run starts at the first command (and not before the truth)
// and ends at the end of the last command's hold (the log's `end`, or the last command),
// or at the end of the truth if earlier: only steps with a true pose are recorded, so every
// metric is taken within the truth's time span. The true pose of a step is
// interpolate_truth at its time. Sightings outside the span are dropped (counted in
// record.parameters). The sensor's reach is the input's (a log's sensor_range), else the
// 99th percentile of the sighted ranges; the seed the log's (else 0); the time step the
// input's, else the median step. The sightings' truth is kept when every sighting has it. The
// estimators start from the log's initial pose, else the true pose at the start. Throws
// ReplayInputError for an input without commands or whose commands and truth do not overlap.
RunInputs replay_inputs(const ReplayInput& input, const ReplayOptions& options);

}  // namespace slamlab
