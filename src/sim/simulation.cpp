#include "sim/simulation.hpp"

#include <cmath>
#include <stdexcept>

#include "core/angles.hpp"
#include "core/motion_model.hpp"
#include "core/range_bearing.hpp"
#include "core/unscented.hpp"
#include "sim/controller.hpp"
#include "core/random.hpp"

namespace slamlab {
namespace {

// Stream numbers of the run's noise sources.
constexpr std::uint64_t kControlStream = 1;
constexpr std::uint64_t kProcessStream = 2;
constexpr std::uint64_t kSensorStream = 3;

template <int N>
Eigen::Matrix<double, N, N> noise_sqrt(const Eigen::Matrix<double, N, N>& cov, const char* what) {
  Eigen::MatrixXd root;
  if (Status s = psd_sqrt(cov, &root); !s) {
    throw std::invalid_argument(std::string(what) + ": " + s.reason());
  }
  return root;
}

}  // namespace

Observations scan_landmarks(const Pose2& pose, const std::vector<Landmark>& landmarks,
                            const SensorOptions& sensor, const Eigen::Matrix2d& noise_sqrt_cov,
                            RandomStream* noise) {
  Observations scan;
  for (const Landmark& l : landmarks) {
    const Eigen::Vector2d position(l.x_m, l.y_m);
    if ((position - pose.head<2>()).norm() > sensor.max_range_m) continue;
    const Eigen::Vector2d z = observe_landmark(pose, position);
    const Eigen::Vector2d e = noise->gaussian<2>(noise_sqrt_cov);
    scan.push_back(Observation{l.id, z(0) + e(0), wrap_angle(z(1) + e(1)), l.signature});
  }
  return scan;
}

SimulatedRun simulate(const SimulationOptions& options) {
  RandomStream control_noise(options.seed, kControlStream);
  RandomStream process_noise(options.seed, kProcessStream);
  RandomStream sensor_noise(options.seed, kSensorStream);
  const Eigen::Matrix2d control_sqrt = noise_sqrt(options.robot.control_noise_cov, "control noise");
  const Eigen::Matrix3d process_sqrt = noise_sqrt(options.robot.process_noise_cov, "process noise");
  const Eigen::Matrix2d sensor_sqrt = noise_sqrt(options.sensor.noise_cov, "sensor noise");

  WaypointController controller(options.path, options.robot.speed_mps,
                                options.robot.max_turn_rate_radps);
  SimulatedRun run;
  Pose2 pose = options.robot.initial_pose;
  pose(2) = wrap_angle(pose(2));
  run.steps.push_back(SimStep{0.0, Control{}, pose,
                              scan_landmarks(pose, options.landmarks, options.sensor,
                                             sensor_sqrt, &sensor_noise)});

  // Counting steps, not adding dt, keeps t exact and the step count independent of rounding.
  const auto max_steps = static_cast<long>(std::floor(options.duration_s / options.dt_s + 1e-9));
  for (long k = 1; k <= max_steps; ++k) {
    const std::optional<Control> command = controller.command(pose, options.dt_s);
    if (!command) break;
    const Eigen::Vector2d u_noise = control_noise.gaussian<2>(control_sqrt);
    const Control actual{command->v_mps + u_noise(0), command->omega_radps + u_noise(1)};
    pose = motion_step(pose, actual, options.dt_s);
    pose += process_noise.gaussian<3>(process_sqrt);
    pose(2) = wrap_angle(pose(2));
    run.steps.push_back(SimStep{static_cast<double>(k) * options.dt_s, *command, pose,
                                scan_landmarks(pose, options.landmarks, options.sensor,
                                               sensor_sqrt, &sensor_noise)});
  }
  // The path may be finished exactly at the last allowed step.
  run.path_completed = controller.done() || !controller.command(pose, options.dt_s);
  return run;
}

}  // namespace slamlab
