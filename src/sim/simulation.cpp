#include "sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/angles.hpp"
#include "core/motion_model.hpp"
#include "core/random.hpp"
#include "core/range_bearing.hpp"
#include "core/unscented.hpp"
#include "io/input_checks.hpp"
#include "sim/controller.hpp"

namespace slamlab {
namespace {

// Stream numbers of the run's noise sources.
constexpr std::uint64_t kControlStream = 1;
constexpr std::uint64_t kProcessStream = 2;
constexpr std::uint64_t kSensorStream = 3;
// The sensor's failures draw from streams of their own, so that turning one on
// leaves every other draw of the run as it was.
constexpr std::uint64_t kDetectionStream = 4;
constexpr std::uint64_t kMisidentificationStream = 5;
constexpr std::uint64_t kClutterStream = 6;

// A Poisson number with mean `mean` (Knuth's product of uniforms; the scenario keeps the
// mean small enough for exp(-mean) to be a normal double).
int poisson(double mean, RandomStream* stream) {
  const double limit = std::exp(-mean);
  int count = 0;
  for (double product = stream->uniform(); product > limit; product *= stream->uniform()) ++count;
  return count;
}

// An index in [0, n) from one uniform draw.
std::size_t uniform_index(std::size_t n, RandomStream* stream) {
  return std::min(n - 1, static_cast<std::size_t>(stream->uniform() * static_cast<double>(n)));
}

template <int N>
Eigen::Matrix<double, N, N> noise_sqrt(const Eigen::Matrix<double, N, N>& cov, const char* what) {
  Eigen::MatrixXd root;
  if (Status s = psd_sqrt(cov, &root); !s) {
    throw std::invalid_argument(std::string(what) + ": " + s.reason());
  }
  return root;
}

// A range sensor reports no negative range: a landmark closer than the noise reads as 0 m
// (every reader, the log's included, refuses a negative range as nonsense).
double measured_range(double true_range_m, double noise_m) {
  return std::max(0.0, true_range_m + noise_m);
}

}  // namespace

Scan scan_landmarks(const Pose2& pose, const std::vector<Landmark>& landmarks,
                    const SensorOptions& sensor, const Eigen::Matrix2d& noise_sqrt_cov,
                    RandomStream* noise) {
  Scan scan;
  for (const Landmark& l : landmarks) {
    const Eigen::Vector2d position(l.x_m, l.y_m);
    if ((position - pose.head<2>()).norm() > sensor.max_range_m) continue;
    const Eigen::Vector2d z = observe_landmark(pose, position);
    const Eigen::Vector2d e = noise->gaussian<2>(noise_sqrt_cov);
    scan.push_back(
        Sighting{l.id, measured_range(z(0), e(0)), wrap_angle(z(1) + e(1)), l.signature});
  }
  return scan;
}

Scan scan_world(const Pose2& pose, const std::vector<Landmark>& landmarks,
                const SensorOptions& sensor, const Eigen::Matrix2d& noise_sqrt_cov,
                RandomStream* noise, const SensorFailureStreams& failures,
                std::vector<SightingTruth>* truth) {
  const bool detection = sensor.detection_probability < 1.0 && failures.detection;
  const bool misidentification =
      sensor.misidentification_probability > 0.0 && failures.misidentification;
  const bool clutter = sensor.clutter_rate > 0.0 && failures.clutter;
  Scan scan;
  truth->clear();
  for (std::size_t j = 0; j < landmarks.size(); ++j) {
    const Landmark& l = landmarks[j];
    const Eigen::Vector2d position(l.x_m, l.y_m);
    if ((position - pose.head<2>()).norm() > sensor.max_range_m) continue;
    const Eigen::Vector2d z = observe_landmark(pose, position);
    // The noise is drawn for a missed landmark too, so the detection probability does not
    // change the noise of the sightings that remain.
    const Eigen::Vector2d e = noise->gaussian<2>(noise_sqrt_cov);
    const bool seen = !detection || failures.detection->uniform() < sensor.detection_probability;
    int reported_id = l.id;
    if (misidentification &&
        failures.misidentification->uniform() < sensor.misidentification_probability &&
        landmarks.size() > 1) {
      // Uniformly among the other landmarks: skip over this one.
      std::size_t other = uniform_index(landmarks.size() - 1, failures.misidentification);
      if (other >= j) ++other;
      reported_id = landmarks[other].id;
    }
    if (!seen) continue;
    scan.push_back(
        Sighting{reported_id, measured_range(z(0), e(0)), wrap_angle(z(1) + e(1)), l.signature});
    truth->push_back(SightingTruth{false, l.id});
  }
  if (clutter) {
    const int count = poisson(sensor.clutter_rate, failures.clutter);
    for (int c = 0; c < count; ++c) {
      RandomStream* draw = failures.clutter;
      Sighting o;
      o.range_m = sensor.max_range_m * (1.0 - draw->uniform());  // (0, max_range]
      o.bearing_rad = kPi * (1.0 - 2.0 * draw->uniform());       // (-pi, pi]
      o.landmark_id = landmarks.empty() ? -1 : landmarks[uniform_index(landmarks.size(), draw)].id;
      o.signature = 0;
      // At a random place in the scan, so that the order tells an estimator nothing.
      const auto at = static_cast<std::ptrdiff_t>(uniform_index(scan.size() + 1, draw));
      scan.insert(scan.begin() + at, o);
      truth->insert(truth->begin() + at, SightingTruth{true, -1});
    }
  }
  return scan;
}

SimulatedRun simulate(const SimulationOptions& options) {
  RandomStream control_noise(options.seed, kControlStream);
  RandomStream process_noise(options.seed, kProcessStream);
  RandomStream sensor_noise(options.seed, kSensorStream);
  RandomStream detection(options.seed, kDetectionStream);
  RandomStream misidentification(options.seed, kMisidentificationStream);
  RandomStream clutter(options.seed, kClutterStream);
  const SensorFailureStreams failures{&detection, &misidentification, &clutter};
  const Eigen::Matrix2d control_sqrt = noise_sqrt(options.robot.control_noise_cov, "control noise");
  const Eigen::Matrix3d process_sqrt = noise_sqrt(options.robot.process_noise_cov, "process noise");
  const Eigen::Matrix2d sensor_sqrt = noise_sqrt(options.sensor.noise_cov, "sensor noise");

  if (!options.robot.motion) throw std::invalid_argument("simulation: no motion model");
  WaypointController controller(options.path, options.robot.speed_mps,
                                options.robot.max_turn_rate_radps, options.robot.car);
  SimulatedRun run;
  Pose2 pose = options.robot.initial_pose;
  pose(2) = wrap_angle(pose(2));
  auto scan_at = [&](double t_s, const Control& command, const Pose2& at) {
    SimStep step{t_s, command, at, {}, {}};
    step.scan = scan_world(at, options.landmarks, options.sensor, sensor_sqrt, &sensor_noise,
                           failures, &step.truth);
    run.steps.push_back(std::move(step));
  };
  scan_at(0.0, Control{}, pose);

  // Counting steps, not adding dt, keeps t exact and the step count independent of rounding.
  const std::optional<std::uint64_t> max_steps =
      input_checks::step_count(options.duration_s, options.dt_s);
  if (!max_steps) {
    throw std::invalid_argument("simulation: duration / dt is not a step count from 0 to " +
                                std::to_string(input_checks::kMaxSteps));
  }
  for (std::uint64_t k = 1; k <= *max_steps; ++k) {
    const std::optional<Control> command = controller.command(pose, options.dt_s);
    if (!command) break;
    const Eigen::Vector2d u_noise = control_noise.gaussian<2>(control_sqrt);
    const Control actual{command->v_mps + u_noise(0), command->omega_radps + u_noise(1)};
    pose = options.robot.motion->step(pose, actual, options.dt_s);
    pose += process_noise.gaussian<3>(process_sqrt);
    pose(2) = wrap_angle(pose(2));
    scan_at(static_cast<double>(k) * options.dt_s, *command, pose);
  }
  // The path may be finished exactly at the last allowed step.
  run.path_completed = controller.done() || !controller.command(pose, options.dt_s);
  return run;
}

}  // namespace slamlab
