#include "core/ekf.hpp"

#include "core/angles.hpp"
#include "core/motion_model.hpp"
#include "core/range_bearing.hpp"

namespace slamlab {

Status ExtendedKalmanFilter::predict(const Control& u, double dt_s) {
  Eigen::Matrix3d J_f_pose;
  Eigen::Matrix<double, 3, 2> J_f_u;
  const Pose2 pose = setup_.motion->step(state_.pose(), u, dt_s, &J_f_pose, &J_f_u);
  // Control noise M enters through J_f_u; R is added on the pose (Probabilistic Robotics,
  // Table 7.2 lines 2-7, with an additive R; docs/models.md, Motion).
  const Eigen::Matrix3d pose_cov = J_f_pose * state_.pose_cov() * J_f_pose.transpose() +
                                   J_f_u * setup_.noise.control_cov * J_f_u.transpose() +
                                   setup_.noise.process_cov;
  state_.predict(pose, pose_cov, J_f_pose);
  if (consider_) consider_->predict(J_f_pose, dt_s);
  advance_provisional(dt_s);
  if (!pose.allFinite() || !pose_cov.allFinite()) {
    return Status::failure("prediction produced a non-finite pose or covariance");
  }
  return Status::ok();
}

Status ExtendedKalmanFilter::correct(const std::vector<PairedSighting>& sightings) {
  std::vector<int> local;
  const std::vector<int> idx = involved_indices(sightings, &local);
  const auto d = static_cast<Eigen::Index>(idx.size());
  const auto m = static_cast<Eigen::Index>(2 * sightings.size());

  const Pose2 pose = state_.pose();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, d);  // over the involved indices only
  Eigen::VectorXd nu(m);
  for (std::size_t i = 0; i < sightings.size(); ++i) {
    const PairedSighting& s = sightings[i];
    const Eigen::Vector2d landmark =
        s.slot >= 0 ? state_.landmark_mean(s.slot) : s.known_position_m;
    Eigen::Matrix<double, 2, 3> J_z_pose;
    Eigen::Matrix2d J_z_landmark;
    const Eigen::Vector2d z_hat = observe_landmark(pose, landmark, &J_z_pose, &J_z_landmark);
    const auto r = static_cast<Eigen::Index>(2 * i);
    H.block<2, 3>(r, 0) = J_z_pose;
    if (s.slot >= 0) H.block<2, 2>(r, local[i]) = J_z_landmark;
    nu(r) = s.z(0) - z_hat(0);
    nu(r + 1) = angle_diff(s.z(1), z_hat(1));
  }

  const Eigen::MatrixXd P_local = state_.block(idx);
  Eigen::MatrixXd S = H * P_local * H.transpose() + stacked_sensor_cov(sightings.size());
  if (consider_) {
    if (Status st = augment_for_consider(sightings, &H, &S); !st) return st;
  }
  return gated_update(idx, H, S, nu, sightings);  // the innovation gate, off unless asked
}

Status ExtendedKalmanFilter::add_landmark(int landmark_id, const Eigen::Vector2d& z) {
  Eigen::Matrix<double, 2, 3> J_m_pose;
  Eigen::Matrix2d J_m_z;
  const Eigen::Vector2d mean = landmark_from_sighting(state_.pose(), z, &J_m_pose, &J_m_z);
  // The full linearized initialization: P_mm = J_m_pose P_rr J_m_pose^T + J_m_z Q J_m_z^T and
  // P_mx = J_m_pose P_rx, so the new landmark is correlated with the robot and the whole map.
  const Eigen::Matrix3d P_rr = state_.pose_cov();
  const Eigen::Matrix2d cov =
      J_m_pose * P_rr * J_m_pose.transpose() + J_m_z * setup_.noise.sensor_cov * J_m_z.transpose();
  if (!mean.allFinite() || !cov.allFinite()) {
    return Status::failure("landmark " + std::to_string(landmark_id) +
                           " initialization is not finite");
  }
  return state_.add_landmark(landmark_id, mean, cov, J_m_pose, J_m_pose * P_rr);
}

}  // namespace slamlab
