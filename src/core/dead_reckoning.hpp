#pragma once

#include "core/estimator.hpp"

namespace slamlab {

// Integrates the commands alone and ignores every sighting: the baseline every filter is
// compared with. Its covariance is propagated as the EKF's prediction (G P G^T + V M V^T + R)
// so its NEES is meaningful too.
class DeadReckoning final : public Estimator {
 public:
  explicit DeadReckoning(const EstimatorSetup& setup);

  std::string name() const override { return "dr"; }
  Status predict(const Control& u, double dt_s) override;
  Status update(const Scan&) override { return Status::ok(); }

  Pose2 pose_mean() const override { return pose_; }
  Eigen::Matrix3d pose_covariance() const override { return cov_; }
  std::vector<LandmarkEstimate> landmarks() const override { return {}; }
  int landmark_count() const override { return 0; }

 private:
  NoiseModel noise_;
  std::shared_ptr<const MotionModel> motion_;
  Pose2 pose_;
  Eigen::Matrix3d cov_;
};

}  // namespace slamlab
