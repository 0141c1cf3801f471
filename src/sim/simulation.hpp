#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/estimator_registry.hpp"  // EstimatorOptions
#include "core/motion_model.hpp"
#include "core/types.hpp"
#include "record/run_record.hpp"

namespace slamlab {

struct RobotOptions {
  Pose2 initial_pose = Pose2::Zero();                           // true initial pose
  Eigen::Matrix3d initial_cov = Eigen::Matrix3d::Zero();        // Sigma_0 of the estimate
  double speed_mps = 0.0;                                       // commanded forward speed
  double max_turn_rate_radps = 0.0;                             // |omega| limit
  Eigen::Matrix2d control_noise_cov = Eigen::Matrix2d::Zero();  // M
  Eigen::Matrix3d process_noise_cov = Eigen::Matrix3d::Zero();  // R
  // How the robot moves (the truth's model and the estimators'). A car (car set) is steered
  // by pure pursuit toward the waypoints; its pose is the laser's (core/motion_model.hpp).
  std::shared_ptr<const MotionModel> motion = unicycle_model();
  std::optional<CarGeometry> car;
};

struct SensorOptions {
  double max_range_m = 0.0;
  Eigen::Matrix2d noise_cov = Eigen::Matrix2d::Zero();  // Q on (range, bearing)
  // What goes wrong. The defaults are the perfect sensor, and with them no extra random
  // number is drawn, so the scans are the perfect sensor's, draw for draw.
  double detection_probability = 1.0;  // a landmark in range is seen with this probability
  // A sighting reports the id of another landmark, chosen uniformly among all the others
  // of the map (its range, bearing and signature stay those of the landmark really seen).
  double misidentification_probability = 0.0;
  // Mean number of false sightings per scan (Poisson): range uniform in (0, max_range],
  // bearing uniform in (-pi, pi] (the sensor sees all around), the id of a landmark chosen
  // uniformly from the map (-1 with an empty map), signature 0.
  double clutter_rate = 0.0;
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
  EstimatorOptions estimators;  // the estimators' settings from the scenario
};

// One control period of the simulated world: the command issued at the start of the step
// (what the estimators are given), the pose it led to, and the scan taken there.
struct SimStep {
  double t_s = 0.0;  // time at the end of the step
  Control command;
  Pose2 true_pose = Pose2::Zero();
  Scan scan;
  std::vector<SightingTruth> truth;  // per sighting of scan: where it really came from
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
// L e (L L^T = Q) drawn from `noise`. The perfect sensor: sensor's failure settings are
// not applied (see scan_world).
Scan scan_landmarks(const Pose2& pose, const std::vector<Landmark>& landmarks,
                    const SensorOptions& sensor, const Eigen::Matrix2d& noise_sqrt_cov,
                    RandomStream* noise);

// The random streams of the sensor's failures, each drawn only when its failure is on.
struct SensorFailureStreams {
  RandomStream* detection = nullptr;
  RandomStream* misidentification = nullptr;
  RandomStream* clutter = nullptr;
};

// The scan with the sensor's failures (missed detections, misidentified ids, clutter) and
// the truth of each sighting in `truth`. With the failures off it equals scan_landmarks,
// draw for draw.
Scan scan_world(const Pose2& pose, const std::vector<Landmark>& landmarks,
                const SensorOptions& sensor, const Eigen::Matrix2d& noise_sqrt_cov,
                RandomStream* noise, const SensorFailureStreams& failures,
                std::vector<SightingTruth>* truth);

}  // namespace slamlab
