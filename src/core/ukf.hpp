#pragma once

#include "core/gaussian_filter.hpp"

namespace slamlab {

// Unscented Kalman filter for localization and SLAM with known correspondences
// (Probabilistic Robotics, Table 7.4, with the scaled unscented transform of Julier 2002).
// Sigma points are drawn only over what each step changes or reads, never over the whole
// map:
//  - predict: over (pose, control noise); the robot-map cross covariances follow through
//    the statistical linearization G = Cov(pose', pose) P_rr^-1;
//  - update: over the robot and the sighted landmarks; the cross covariance of the rest of
//    the map with z is P_xa P_aa^-1 P_az (exact for a Gaussian, since z depends on x only
//    through those states);
//  - a new landmark: over (pose, measurement noise), with its cross covariances by the same
//    linearization.
class UnscentedKalmanFilter final : public GaussianFilter {
 public:
  explicit UnscentedKalmanFilter(const EstimatorSetup& setup) : GaussianFilter(setup) {}

  std::string name() const override { return "ukf"; }
  Status predict(const Control& u, double dt_s) override;

 protected:
  Status correct(const std::vector<PairedSighting>& sightings) override;
  Status add_landmark(int landmark_id, const Eigen::Vector2d& z) override;
};

}  // namespace slamlab
