// The innovation the Gaussian filters expose (the seam of the NIS metric) against the
// Kalman innovation written out, through the gate and for the estimators without one.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <memory>

#include "core/angles.hpp"
#include "core/estimator.hpp"
#include "core/range_bearing.hpp"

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

}  // namespace
}  // namespace slamlab
