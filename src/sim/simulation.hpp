#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/types.hpp"

namespace slamlab {

struct RobotOptions {
  Pose2 initial_pose = Pose2::Zero();                     // true initial pose
  Eigen::Matrix3d initial_cov = Eigen::Matrix3d::Zero();  // Sigma_0 of the estimate
  double speed_mps = 0.0;                                 // commanded forward speed
  double max_turn_rate_radps = 0.0;                       // |omega| limit
  Eigen::Matrix2d control_noise_cov = Eigen::Matrix2d::Zero();  // M
  Eigen::Matrix3d process_noise_cov = Eigen::Matrix3d::Zero();  // R
};

struct SensorOptions {
  double max_range_m = 0.0;
  Eigen::Matrix2d noise_cov = Eigen::Matrix2d::Zero();  // Q on (range, bearing)
};

struct PathOptions {
  std::vector<Eigen::Vector2d> waypoints_m;
  double tolerance_m = 0.05;
  int loops = 1;
};

// Everything the simulated world needs; filled by the scenario loader or by tests.
struct SimulationOptions {
  double dt_s = 0.1;
  double duration_s = 600.0;
  std::uint64_t seed = 1;
  std::vector<Landmark> landmarks;
  RobotOptions robot;
  SensorOptions sensor;
  PathOptions path;
};

// One control period of the simulated world: the command issued at the start of the step
// (what the estimators are given), the pose it led to, and the scan taken there.
struct SimStep {
  double t_s = 0.0;  // time at the end of the step
  Control command;
  Pose2 true_pose = Pose2::Zero();
  Observations scan;
};

// The world of one run: the waypoint controller steers the true robot (an ideal path
// follower, so every estimator gets the same commands), true motion carries control and
// process noise, and every landmark within range is seen with sensor noise. All draws come
// from streams derived from options.seed. steps[0] is the initial pose at t = 0 with no
// command and no scan.
struct SimulatedRun {
  std::vector<SimStep> steps;
  bool path_completed = false;
};

// Throws std::invalid_argument when a noise covariance has no square root (the scenario
// loader refuses such files first).
SimulatedRun simulate(const SimulationOptions& options);

class RandomStream;
// The scan from a pose: every landmark within max_range, range and bearing with noise
// L e (L L^T = Q) drawn from `noise`.
Observations scan_landmarks(const Pose2& pose, const std::vector<Landmark>& landmarks,
                            const SensorOptions& sensor, const Eigen::Matrix2d& noise_sqrt_cov,
                            RandomStream* noise);

}  // namespace slamlab
