#include "core/dead_reckoning.hpp"

#include "core/motion_model.hpp"

namespace slamlab {

DeadReckoning::DeadReckoning(const EstimatorSetup& setup)
    : noise_(setup.noise),
      motion_(setup.motion),
      pose_(setup.initial_pose),
      cov_(setup.initial_cov) {}

Status DeadReckoning::predict(const Control& u, double dt_s) {
  Eigen::Matrix3d J_f_pose;
  Eigen::Matrix<double, 3, 2> J_f_u;
  pose_ = motion_->step(pose_, u, dt_s, &J_f_pose, &J_f_u);
  cov_ = J_f_pose * cov_ * J_f_pose.transpose() + J_f_u * noise_.control_cov * J_f_u.transpose() +
         noise_.process_cov;
  cov_ = 0.5 * (cov_ + cov_.transpose());
  if (!pose_.allFinite() || !cov_.allFinite()) {
    return Status::failure("dead reckoning produced a non-finite pose");
  }
  return Status::ok();
}

}  // namespace slamlab
