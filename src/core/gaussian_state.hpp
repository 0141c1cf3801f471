#pragma once

#include <Eigen/Core>
#include <unordered_map>
#include <vector>

#include "core/status.hpp"
#include "core/types.hpp"

namespace slamlab {

// Mean and covariance of the stacked state [x, y, theta, m1x, m1y, m2x, m2y, ...] shared by
// the Gaussian SLAM and localization filters.
//
// Only the lower triangle of the covariance is stored and kept up to date: a Kalman update
// is the symmetric rank-m downdate P -= W W^T, whose cost is halved this way and which keeps
// P exactly symmetric by construction. Storage grows geometrically, so adding a landmark does
// not copy the whole matrix each time.
class GaussianState {
 public:
  GaussianState(const Pose2& pose, const Eigen::Matrix3d& pose_cov);

  int dim() const { return dim_; }
  int landmark_count() const { return static_cast<int>(ids_.size()); }
  // Slot of a mapped landmark, or -1. Its state index is 3 + 2 * slot.
  int slot_of(int landmark_id) const;
  int id_at(int slot) const { return ids_[slot]; }
  static int index_of_slot(int slot) { return 3 + 2 * slot; }

  Eigen::VectorBlock<const Eigen::VectorXd> mean() const { return mean_.head(dim_); }
  Pose2 pose() const { return mean_.head<3>(); }
  Eigen::Vector2d landmark_mean(int slot) const { return mean_.segment<2>(index_of_slot(slot)); }

  double cov(int i, int j) const { return i >= j ? cov_(i, j) : cov_(j, i); }
  Eigen::Matrix3d pose_cov() const;
  Eigen::Matrix2d landmark_cov(int slot) const;
  // Full columns P(:, idx), dim x idx.size(), assembled from the lower triangle.
  Eigen::MatrixXd columns(const std::vector<int>& idx) const;
  // P(idx, idx).
  Eigen::MatrixXd block(const std::vector<int>& idx) const;

  // Prediction of the robot part: the pose and its covariance are replaced, the
  // robot-landmark cross covariances become P_mr * G^T (G: d pose' / d pose, analytic for
  // the EKF, statistically linearized for the UKF). Landmarks do not move: O(n).
  void predict(const Pose2& pose, const Eigen::Matrix3d& pose_cov, const Eigen::Matrix3d& G);

  // Kalman update from the cross covariance C = Cov(x, z) (dim x m), the innovation
  // covariance S (m x m) and the innovation nu (angles already wrapped):
  //   x += C S^-1 nu,  P -= C S^-1 C^T  (= W W^T with W = C L^-T, S = L L^T).
  // Fails, changing nothing, when S is not positive definite; fails after the update when
  // the result is not finite or a variance is no longer positive.
  Status update(const Eigen::MatrixXd& C, const Eigen::MatrixXd& S, const Eigen::VectorXd& nu);

  // Appends a landmark with its mean, covariance and cross covariance with the current
  // state (2 x dim).
  void add_landmark(int landmark_id, const Eigen::Vector2d& mean_m,
                    const Eigen::Matrix2d& cov_m2, const Eigen::MatrixXd& cross);

  // Reserves storage for this many landmarks in all (benchmarks, known map sizes).
  void reserve_landmarks(int count);

  // Threads for the covariance update of large maps (1 or 2; results do not depend on it).
  void set_threads(int threads) { threads_ = threads; }

 private:
  static constexpr int kPanelWidth = 128;
  // Below this state size a second thread costs more than it saves.
  static constexpr int kParallelMinDim = 600;

  void grow_to(int capacity);
  void lower_downdate(const Eigen::MatrixXd& W);

  int threads_ = 2;

  int dim_ = 3;
  Eigen::VectorXd mean_;
  Eigen::MatrixXd cov_;  // capacity x capacity; the lower triangle of the top-left dim_ block
  std::vector<int> ids_;
  std::unordered_map<int, int> slot_by_id_;
};

}  // namespace slamlab
