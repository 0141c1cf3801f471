#include "core/dead_reckoning.hpp"

#include "core/motion_model.hpp"

namespace slamlab {

DeadReckoning::DeadReckoning(const EstimatorSetup& setup)
    : noise_(setup.noise), pose_(setup.initial_pose), cov_(setup.initial_cov) {}

Status DeadReckoning::predict(const Control& u, double dt_s) {
  Eigen::Matrix3d G;
  Eigen::Matrix<double, 3, 2> V;
  pose_ = motion_step(pose_, u, dt_s, &G, &V);
  cov_ = G * cov_ * G.transpose() + V * noise_.control_cov * V.transpose() + noise_.process_cov;
  cov_ = 0.5 * (cov_ + cov_.transpose());
  if (!pose_.allFinite() || !cov_.allFinite()) {
    return Status::failure("dead reckoning produced a non-finite pose");
  }
  return Status::ok();
}

}  // namespace slamlab
