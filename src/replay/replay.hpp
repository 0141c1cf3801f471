#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/estimator.hpp"
#include "metrics/metrics.hpp"
#include "record/run_record.hpp"
#include "replay/replay_input.hpp"

namespace slamlab {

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
  int snapshot_every = 1;         // landmark snapshots every this many steps (and the last)
  std::function<void(int done, int total)> progress;  // per filter; may be empty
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
};
MrclamNoiseDefaults mrclam_noise_defaults();
ReplayOptions mrclam_replay_options(Problem problem, const MrclamNoiseDefaults& noise);

// What a slamlab log says about its own run (noise, initial covariance, mode), so that its
// replay reproduces the run; the caller may override any field afterwards.
ReplayOptions log_replay_options(const ReplayInput& log);

// The true pose at t: linear interpolation between the Vicon samples around t, the heading
// along the shorter arc (unwrapped, then wrapped). Empty outside the truth's time span.
std::optional<Pose2> interpolate_truth(const std::vector<TruthSample>& truth, double t_s);

// Runs every filter on the recorded events and collects the run record, event by event:
// the step times are the start, every distinct command time and sighting time, and the
// end; from one step to the next each filter predicts with the command in force (the last
// one issued at or before the earlier step: zero-order hold) over the time between them
// (never 0: equal times are one step), then updates with the sightings taken at the later
// step, so each sighting is applied at its own time. The run starts at the first command
// (and not before the truth) and ends at the end of the last command's hold (the log's
// `end`, or the last command), or at the end of the truth if earlier: only steps with a
// true pose are recorded, so every metric is taken within the truth's time span. The true
// pose of a step is interpolate_truth at its time. Sightings outside the span are dropped
// (counted in record.parameters). The initial pose is the log's, else the true pose at the
// start. Throws std::invalid_argument for an unknown filter name or an input without
// commands.
RunRecord replay_run(const ReplayInput& input, const ReplayOptions& options);

// Best rigid motion (rotation and translation, no scale) taking points `from` onto `to`,
// least squares: the closed form of Umeyama, "Least-squares estimation of transformation
// parameters between two point patterns", IEEE PAMI 13(4), 1991 (the 2-D Kabsch case, where
// the rotation angle is atan2 of the summed cross and dot products of the centred points).
struct RigidTransform2 {
  double rotation_rad = 0.0;
  Eigen::Vector2d translation_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
};
// Needs at least 2 point pairs (else empty).
std::optional<RigidTransform2> align_rigid_2d(const std::vector<Eigen::Vector2d>& from,
                                              const std::vector<Eigen::Vector2d>& to);

// The replay's scores beside the spec's: for SLAM, the final map aligned onto the true map
// by align_rigid_2d, the landmark RMSE after it, and the position RMSE of the trajectory
// moved by the same transform.
struct ReplayScores {
  FilterMetrics metrics;
  std::optional<double> landmark_rmse_aligned_m;
  std::optional<double> position_rmse_aligned_m;
  std::optional<RigidTransform2> alignment;
};
ReplayScores score_replay(const RunRecord& record, const FilterTrack& track);

// metrics.json of the spec (results/metrics_json) with, per filter, landmark_rmse_aligned_m
// and position_rmse_aligned_m (null for localization), and the replay's source.
std::string replay_metrics_json(const RunRecord& record, const std::vector<ReplayScores>& scores);
// metrics.json, landmarks.csv and trajectory.csv into out_dir.
void write_replay_results(const RunRecord& record, const std::vector<ReplayScores>& scores,
                          const std::string& out_dir);

// Sensor and odometry noise measured against the truth (README.md, "Noise defaults").
struct NoiseFit {
  int sightings = 0;
  int range_outliers = 0;          // |range residual| > 1 m, left out of the fit
  double range_bias_m = 0.0, range_std_m = 0.0;
  double bearing_bias_rad = 0.0, bearing_std_rad = 0.0;
  double range_mad_std_m = 0.0, bearing_mad_std_rad = 0.0;  // 1.4826 MAD: robust to outliers
  int windows = 0;
  double window_s = 0.0;
  double median_step_s = 0.0;      // of the replay's event grid
  double distance_error_std_m = 0.0;  // per window, along the heading
  double heading_error_std_rad = 0.0; // per window
  double v_std_mps = 0.0;          // white per-step noise giving that spread over a window
  double omega_std_radps = 0.0;
};
NoiseFit fit_noise(const ReplayInput& input, double window_s = 1.0);

}  // namespace slamlab
