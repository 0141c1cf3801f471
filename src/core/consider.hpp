#pragma once

#include <Eigen/Core>
#include <unordered_map>
#include <vector>

#include "core/consider_params.hpp"
#include "core/types.hpp"

namespace slamlab {

// The consider parameters of known-map localization (ConsiderParams) for a Gaussian filter
// whose state is the pose x: c = (e_x, e_y, b_r, b_b) per known landmark, the true landmark
// at the known position plus (e_x, e_y), and its sighting z = h(x, l + e) + (b_r, b_b) + w.
// The Schmidt-Kalman filter (S. F. Schmidt 1966; Simon, "Optimal State Estimation", 2006,
// section 7.5; Brink, "Partial-Update Schmidt-Kalman Filter", JGCD 40(9), 2017) carries
// P_xc and the constant prior P_cc, never updates c or P_cc, and updates x and P_xx and P_xc
// exactly as the joint filter over (x, c) would.
//
// Use: after each prediction `predict(G, dt)`; before each correction `augment` turns the
// filter's pose-only H and S into the consider ones (the filter then calls
// GaussianState::update with them unchanged); after the state update `commit(kept)` with the
// sightings the gate kept.
class ConsiderBlock {
 public:
  ConsiderBlock(const ConsiderParams& params, const std::vector<Landmark>& known_map);

  // P_xc <- G P_xc (G = d pose' / d pose), the biases' columns times exp(-dt / tau).
  void predict(const Eigen::Matrix3d& G, double dt_s);

  // The sightings of one correction: landmark ids on the known map and the pose mean.
  // H_pose (m x 3: the pose Jacobian, or the UKF's statistical linearization) and S (m x m,
  // without consider terms) in; out, S with them and H such that P_xx H^T = P_xx H_pose^T +
  // P_xc H_c^T = Cov(x, z), so that GaussianState::update applies the Schmidt gain. Caches
  // what commit needs. Fails (returns false) when P_xx does not factor.
  bool augment(const Pose2& pose, const Eigen::Matrix3d& P_xx, const std::vector<int>& landmark_ids,
               Eigen::MatrixXd* H, Eigen::MatrixXd* S);

  // P_xc -= K Cov(z, c) for the sightings kept (indices into the last augment's list), K =
  // Cov(x, z) S^-1 over those rows: the joint update's cross block.
  void commit(const std::vector<Eigen::Index>& kept);

  // d z / d c of one sighting over its landmark's 4 parameters (position error, then the
  // two biases).
  static Eigen::Matrix<double, 2, 4> jacobian(const Pose2& pose, const Eigen::Vector2d& landmark_m);

  const Eigen::MatrixXd& cross_cov() const { return P_xc_; }        // 3 x 4 n, by known-map order
  const Eigen::VectorXd& prior_variances() const { return P_cc_; }  // diagonal of P_cc
  int index_of(int landmark_id) const;                              // column / 4, -1 if none

 private:
  ConsiderParams params_;
  std::unordered_map<int, int> index_;
  std::vector<Eigen::Vector2d> position_m_;
  Eigen::MatrixXd P_xc_;
  Eigen::VectorXd P_cc_;
  // The last augment's Cov(x, z), Cov(z, c) and S.
  Eigen::MatrixXd C_xz_, C_zc_, S_;
  bool pending_ = false;
};

}  // namespace slamlab
