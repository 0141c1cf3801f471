// Localizes against a known two-landmark map with the installed library; exits non-zero
// unless the estimate converges onto the robot from a wrong start.
#include <slamlab/core/estimator.hpp>
#include <slamlab/core/motion_model.hpp>
#include <slamlab/core/range_bearing.hpp>

#include <cmath>
#include <cstdio>

int main() {
  slamlab::EstimatorSetup setup;
  setup.problem = slamlab::Problem::kLocalization;
  // The estimate starts 6 cm and 0.02 rad off; only the sightings can pull it back.
  setup.initial_pose = slamlab::Pose2(0.05, -0.03, 0.02);
  setup.initial_cov = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.05 * 0.05).asDiagonal();
  setup.noise.control_cov = Eigen::Vector2d(1e-4, 1e-4).asDiagonal();
  setup.noise.process_cov = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
  setup.noise.sensor_cov = Eigen::Vector2d(1e-4, 1e-4).asDiagonal();
  setup.known_map = {{1, 1.0, 0.5, 0}, {2, 0.5, -1.0, 0}};
  auto filter = slamlab::make_estimator("ekf", setup);
  if (!filter) return 1;

  slamlab::Pose2 truth = slamlab::Pose2::Zero();
  const slamlab::Control u{0.1, 0.05};
  for (int k = 0; k < 100; ++k) {
    truth = slamlab::motion_step(truth, u, 0.1);
    if (!filter->predict(u, 0.1)) return 1;
    slamlab::Scan scan;
    for (const slamlab::Landmark& l : setup.known_map) {
      const Eigen::Vector2d z = slamlab::observe_landmark(truth, Eigen::Vector2d(l.x_m, l.y_m));
      scan.push_back({l.id, z(0), z(1), 0});
    }
    if (!filter->update(scan)) return 1;
  }
  const double error_m = (filter->pose_mean().head<2>() - truth.head<2>()).norm();
  std::printf("consumer: slamlab::core linked, position error %.2e m\n", error_m);
  return error_m < 5e-3 ? 0 : 1;
}
