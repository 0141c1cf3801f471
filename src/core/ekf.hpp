#pragma once

#include "core/gaussian_filter.hpp"

namespace slamlab {

// Extended Kalman filter for localization and SLAM with known correspondences
// (Thrun, Burgard, Fox, "Probabilistic Robotics", 2005: Table 7.2 for localization,
// Table 10.1 for SLAM), with the motion and sensor models of docs/models.md, all sightings of a
// scan in one batch update and the update restricted to the robot and the sighted landmarks.
class ExtendedKalmanFilter final : public GaussianFilter {
 public:
  explicit ExtendedKalmanFilter(const EstimatorSetup& setup) : GaussianFilter(setup) {}

  std::string name() const override { return "ekf"; }
  Status predict(const Control& u, double dt_s) override;

 protected:
  Status correct(const std::vector<PairedSighting>& sightings) override;
  Status add_landmark(int landmark_id, const Eigen::Vector2d& z) override;
};

}  // namespace slamlab
