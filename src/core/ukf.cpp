#include "core/ukf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>

#include "core/angles.hpp"
#include "core/motion_model.hpp"
#include "core/range_bearing.hpp"
#include "core/unscented.hpp"

namespace slamlab {
namespace {

const std::vector<bool> kPoseAngles{false, false, true};

// Solves P X = B for a symmetric positive semi-definite P; directions in which P has no
// variance get zero (they carry no correlation either).
Eigen::MatrixXd psd_solve(const Eigen::MatrixXd& P, const Eigen::MatrixXd& B) {
  Eigen::LDLT<Eigen::MatrixXd> ldlt(P);
  if (ldlt.info() == Eigen::Success) return ldlt.solve(B);
  // Rank-deficient P (see psd_sqrt): the pseudo-inverse through the eigendecomposition.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(P);
  const Eigen::VectorXd d = eigen.eigenvalues();
  const double tolerance = 1e-12 * std::max(1.0, d.cwiseAbs().maxCoeff());
  const Eigen::VectorXd inverse = (d.array() > tolerance).select(d.cwiseInverse(), 0.0);
  return eigen.eigenvectors() * inverse.asDiagonal() * eigen.eigenvectors().transpose() * B;
}

}  // namespace

Status UnscentedKalmanFilter::predict(const Control& u, double dt_s) {
  // Augmented state (pose, noise on v, noise on omega).
  Eigen::VectorXd mean_a = Eigen::VectorXd::Zero(5);
  mean_a.head<3>() = state_.pose();
  Eigen::MatrixXd cov_a = Eigen::MatrixXd::Zero(5, 5);
  cov_a.topLeftCorner<3, 3>() = state_.pose_cov();
  cov_a.bottomRightCorner<2, 2>() = setup_.noise.control_cov;
  const std::vector<bool> angles{false, false, true, false, false};

  const SigmaWeights w = sigma_weights(5, setup_.unscented);
  Eigen::MatrixXd points;
  if (Status s = sigma_points(mean_a, cov_a, w, angles, &points); !s) {
    return Status::failure("UKF predict: " + s.reason());
  }
  Eigen::Matrix<double, 3, Eigen::Dynamic> moved(3, points.cols());
  for (Eigen::Index c = 0; c < points.cols(); ++c) {
    const Control noisy{u.v_mps + points(3, c), u.omega_radps + points(4, c)};
    moved.col(c) = setup_.motion->step(points.col(c).head<3>(), noisy, dt_s);
  }
  const Eigen::Vector3d pose = weighted_mean(moved, w.mean, kPoseAngles);
  const Eigen::MatrixXd d_moved = deviations(moved, pose, kPoseAngles);
  const Eigen::MatrixXd d_prior = deviations(points.topRows<3>(), mean_a.head<3>(), kPoseAngles);
  const Eigen::Matrix3d pose_cov =
      d_moved * w.covariance.asDiagonal() * d_moved.transpose() + setup_.noise.process_cov;
  const Eigen::Matrix3d cross = d_moved * w.covariance.asDiagonal() * d_prior.transpose();
  // G = Cov(pose', pose) P_rr^-1, so that the map cross covariances become P_mr G^T.
  const Eigen::Matrix3d G = psd_solve(state_.pose_cov(), cross.transpose()).transpose();
  if (!pose.allFinite() || !pose_cov.allFinite() || !G.allFinite()) {
    return Status::failure("UKF predict produced a non-finite pose or covariance");
  }
  state_.predict(pose, pose_cov, G);
  if (consider_) consider_->predict(G, dt_s);
  advance_provisional(dt_s);
  return Status::ok();
}

Status UnscentedKalmanFilter::correct(const std::vector<PairedSighting>& sightings) {
  std::vector<int> local;
  const std::vector<int> idx = involved_indices(sightings, &local);
  const auto d = static_cast<Eigen::Index>(idx.size());
  const auto m = static_cast<Eigen::Index>(2 * sightings.size());

  Eigen::VectorXd mean_a(d);
  for (Eigen::Index i = 0; i < d; ++i) mean_a(i) = state_.mean_at(idx[i]);
  const Eigen::MatrixXd P_aa = state_.block(idx);

  std::vector<bool> state_angles(static_cast<std::size_t>(d), false);
  state_angles[2] = true;
  std::vector<bool> z_angles(static_cast<std::size_t>(m), false);
  for (Eigen::Index r = 1; r < m; r += 2) z_angles[static_cast<std::size_t>(r)] = true;

  const SigmaWeights w = sigma_weights(static_cast<int>(d), setup_.unscented);
  Eigen::MatrixXd points;
  if (Status s = sigma_points(mean_a, P_aa, w, state_angles, &points); !s) {
    return Status::failure("UKF update: " + s.reason());
  }
  Eigen::MatrixXd z_points(m, points.cols());
  for (Eigen::Index c = 0; c < points.cols(); ++c) {
    const Pose2 pose = points.col(c).head<3>();
    for (std::size_t i = 0; i < sightings.size(); ++i) {
      const PairedSighting& s = sightings[i];
      const Eigen::Vector2d landmark =
          s.slot >= 0 ? Eigen::Vector2d(points.col(c).segment<2>(local[i])) : s.known_position_m;
      z_points.col(c).segment<2>(static_cast<Eigen::Index>(2 * i)) =
          observe_landmark(pose, landmark);
    }
  }
  const Eigen::VectorXd z_mean = weighted_mean(z_points, w.mean, z_angles);
  const Eigen::MatrixXd dz = deviations(z_points, z_mean, z_angles);
  const Eigen::MatrixXd dx = deviations(points, mean_a, state_angles);
  Eigen::MatrixXd S =
      dz * w.covariance.asDiagonal() * dz.transpose() + stacked_sensor_cov(sightings.size());
  const Eigen::MatrixXd P_az = dx * w.covariance.asDiagonal() * dz.transpose();

  // The statistical linearization H = P_az^T P_aa^-1: the rest of the state correlates
  // with z only through the sighted states, Cov(x, z) = P(:, idx) H^T.
  Eigen::MatrixXd H = psd_solve(P_aa, P_az).transpose();

  Eigen::VectorXd nu(m);
  for (std::size_t i = 0; i < sightings.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(2 * i);
    nu(r) = sightings[i].z(0) - z_mean(r);
    nu(r + 1) = angle_diff(sightings[i].z(1), z_mean(r + 1));
  }
  // The consider terms linearized at the mean (they are linear in c).
  if (consider_) {
    if (Status st = augment_for_consider(sightings, &H, &S); !st) return st;
  }
  return gated_update(idx, H, S, nu, sightings);  // the innovation gate, off unless asked
}

Status UnscentedKalmanFilter::add_landmark(int landmark_id, const Eigen::Vector2d& z) {
  // Augmented (pose, measured range and bearing) with the sensor noise on the latter.
  Eigen::VectorXd mean_a(5);
  mean_a << state_.pose(), z;
  Eigen::MatrixXd cov_a = Eigen::MatrixXd::Zero(5, 5);
  const Eigen::Matrix3d P_rr = state_.pose_cov();
  cov_a.topLeftCorner<3, 3>() = P_rr;
  cov_a.bottomRightCorner<2, 2>() = setup_.noise.sensor_cov;
  const std::vector<bool> angles{false, false, true, false, true};

  const SigmaWeights w = sigma_weights(5, setup_.unscented);
  Eigen::MatrixXd points;
  if (Status s = sigma_points(mean_a, cov_a, w, angles, &points); !s) {
    return Status::failure("UKF landmark initialization: " + s.reason());
  }
  Eigen::Matrix<double, 2, Eigen::Dynamic> landmark_points(2, points.cols());
  for (Eigen::Index c = 0; c < points.cols(); ++c) {
    landmark_points.col(c) =
        landmark_from_sighting(points.col(c).head<3>(), points.col(c).tail<2>());
  }
  const std::vector<bool> no_angles{false, false};
  const Eigen::Vector2d mean = weighted_mean(landmark_points, w.mean, no_angles);
  const Eigen::MatrixXd dl = deviations(landmark_points, mean, no_angles);
  const Eigen::MatrixXd dr = deviations(points.topRows<3>(), mean_a.head<3>(), kPoseAngles);
  const Eigen::Matrix2d cov = dl * w.covariance.asDiagonal() * dl.transpose();
  const Eigen::Matrix<double, 2, 3> C_mr = dl * w.covariance.asDiagonal() * dr.transpose();

  // Cov(m, x) = J P_rx with J = C_mr P_rr^-1 the statistical linearization; exact C_mr for
  // the robot columns.
  const Eigen::Matrix<double, 2, 3> J = psd_solve(P_rr, C_mr.transpose()).transpose();
  if (!mean.allFinite() || !cov.allFinite() || !J.allFinite() || !C_mr.allFinite()) {
    return Status::failure("landmark " + std::to_string(landmark_id) +
                           " initialization is not finite");
  }
  return state_.add_landmark(landmark_id, mean, cov, J, C_mr);
}

}  // namespace slamlab
