// The innovation the Gaussian filters expose (the seam of the NIS metric) against the
// Kalman innovation written out, through the gate and for the estimators without one; and
// the NEES rule on a run whose covariance starts singular.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include "core/angles.hpp"
#include "core/estimator.hpp"
#include "core/range_bearing.hpp"
#include "metrics/metrics.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"

namespace slamlab {
namespace {

EstimatorSetup localization_setup() {
  EstimatorSetup setup;
  setup.problem = Problem::kLocalization;
  setup.initial_pose = Pose2(0.1, -0.2, 0.3);
  setup.initial_cov = Eigen::Vector3d(0.01, 0.02, 0.005).asDiagonal();
  setup.noise.sensor_cov = Eigen::Vector2d(1e-4, 4e-4).asDiagonal();
  setup.known_map = {Landmark{1, 1.0, 0.5, 0}, Landmark{2, -0.5, 1.0, 0}};
  return setup;
}

TEST(Innovation, EkfExposesTheKalmanInnovationOfItsUpdate) {
  const EstimatorSetup setup = localization_setup();
  std::unique_ptr<Estimator> ekf = make_estimator("ekf", setup);
  ASSERT_TRUE(ekf);
  const Scan scan{Sighting{1, 0.95, 0.05, 0}, Sighting{2, 1.1, 1.9, 0}};
  ASSERT_TRUE(ekf->update(scan));
  // nu = z - h(x), S = H P H^T + Q with H the pose Jacobian, per sighting stacked.
  Eigen::VectorXd nu(4);
  Eigen::MatrixXd H(4, 3);
  for (int i = 0; i < 2; ++i) {
    const Landmark& l = setup.known_map[static_cast<std::size_t>(i)];
    Eigen::Matrix<double, 2, 3> J;
    const Eigen::Vector2d z_hat = observe_landmark(setup.initial_pose, {l.x_m, l.y_m}, &J);
    nu(2 * i) = scan[static_cast<std::size_t>(i)].range_m - z_hat(0);
    nu(2 * i + 1) = angle_diff(scan[static_cast<std::size_t>(i)].bearing_rad, z_hat(1));
    H.middleRows<2>(2 * i) = J;
  }
  Eigen::MatrixXd S = H * setup.initial_cov * H.transpose();
  S.block<2, 2>(0, 0) += setup.noise.sensor_cov;
  S.block<2, 2>(2, 2) += setup.noise.sensor_cov;
  const Innovation got = ekf->last_innovation();
  ASSERT_EQ(got.dof(), 4);
  EXPECT_LT((got.nu - nu).norm(), 1e-14);
  EXPECT_LT((got.S - S).norm(), 1e-14);
  ASSERT_TRUE(got.nis().has_value());
  EXPECT_NEAR(*got.nis(), nu.dot(S.ldlt().solve(nu)), 1e-10 * *got.nis());
  // A scan that corrects nothing leaves no innovation behind.
  ASSERT_TRUE(ekf->update(Scan{}));
  EXPECT_EQ(ekf->last_innovation().dof(), 0);
  EXPECT_FALSE(ekf->last_innovation().nis().has_value());
}

TEST(Innovation, TheGateLeavesTheRejectedSightingOut) {
  EstimatorSetup setup = localization_setup();
  setup.innovation_gate.probability = 0.99;
  for (const char* name : {"ekf", "ukf"}) {
    SCOPED_TRACE(name);
    std::unique_ptr<Estimator> f = make_estimator(name, setup);
    ASSERT_TRUE(f);
    // Sighting 2 is a metre off its landmark: far outside the 99 % gate.
    const Eigen::Vector2d z1 = observe_landmark(setup.initial_pose, {1.0, 0.5});
    const Eigen::Vector2d z2 = observe_landmark(setup.initial_pose, {-0.5, 1.0});
    ASSERT_TRUE(f->update(Scan{Sighting{1, z1(0), z1(1), 0}, Sighting{2, z2(0) + 1.0, z2(1), 0}}));
    const Innovation got = f->last_innovation();
    ASSERT_EQ(got.dof(), 2);
    // The kept sighting is the predicted one (the UKF's prediction is its sigma points'
    // mean, not h of the mean, hence not exactly).
    EXPECT_LT(got.nu.norm(), 0.02);
    EXPECT_LT(*got.nis(), 0.1);
  }
}

TEST(Innovation, SampleBasedEstimatorsHaveNone) {
  EstimatorSetup setup = localization_setup();
  setup.particles.count = 50;
  for (const char* name : {"pf", "dr"}) {
    SCOPED_TRACE(name);
    std::unique_ptr<Estimator> f = make_estimator(name, setup);
    ASSERT_TRUE(f);
    ASSERT_TRUE(f->update(Scan{Sighting{1, 0.95, 0.05, 0}}));
    EXPECT_EQ(f->last_innovation().dof(), 0);
  }
}

TEST(NeesRule, ASingularStartIsUndefinedNotHuge) {
  // Zero initial covariance and no additive process noise: P is zero at step 0 and, with
  // two control noises driving three pose coordinates, of rank 2 at step 1. Its NEES there
  // would be e^T P^-1 e over a direction P holds only by rounding.
  Scenario s = load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/seed-slam.json");
  s.sim.robot.initial_cov.setZero();
  s.sim.robot.process_noise_cov.setZero();
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = {"ekf", "ukf"};
  options.unscented = s.unscented;
  const RunRecord record = run_filters(s.sim, simulate(s.sim), options);
  for (const FilterTrack& t : record.filters) {
    SCOPED_TRACE(t.name);
    ASSERT_EQ(t.status, TrackStatus::kOk);
    const FilterMetrics m = compute_metrics(record, t);
    EXPECT_EQ(m.nees_undefined_steps, 2);
    EXPECT_TRUE(std::isnan(m.nees[0]));
    EXPECT_TRUE(std::isnan(m.nees[1]));
    EXPECT_GT(correlation_condition_number(t.pose_cov[1]), kMaxNeesConditionNumber);
    EXPECT_FALSE(std::isnan(m.nees[2]));
    ASSERT_TRUE(m.anees.has_value());
    EXPECT_LT(*m.anees, 10.0);
    // What the rule leaves out: where a Cholesky factor exists, a value no consistent
    // filter gives (the EKF's step 1 gives about 3e10).
    const Eigen::LLT<Eigen::Matrix3d> llt(t.pose_cov[1]);
    if (llt.info() == Eigen::Success) {
      Eigen::Vector3d e = record.true_pose[1] - t.mean[1];
      e(2) = angle_diff(record.true_pose[1](2), t.mean[1](2));
      std::cout << "[ measured ] " << t.name << ": step 1 NEES without the rule "
                << llt.matrixL().solve(e).squaredNorm() << ", ANEES with it " << *m.anees << "\n";
    }
    EXPECT_GT(m.nis.steps, 0);
  }
}

}  // namespace
}  // namespace slamlab
