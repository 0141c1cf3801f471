#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <unordered_map>
#include <vector>

#include "core/status.hpp"
#include "core/types.hpp"

namespace slamlab {

// Mean and covariance of the stacked state [x, y, theta, m1x, m1y, m2x, m2y, ...] shared by
// the Gaussian SLAM and localization filters.
//
// Only the lower triangle of the covariance is stored: a Kalman update is the symmetric
// rank-m downdate P -= W W^T, whose cost is halved this way and which keeps P exactly
// symmetric by construction. Storage grows geometrically, so adding a landmark does not copy
// the whole matrix each time.
//
// Large maps use the compressed filter of Guivant and Nebot (2001), which is exact: while
// the robot only sees the landmarks of an "active" set A (the robot and the landmarks near
// it), predictions and updates touch A alone, O(|A|^2) per step, and their effect on the
// rest B of the map is accumulated in |A| x |A| matrices (phi, psi, theta):
//   P_AB = phi P_AB(0),  P_BB = P_BB(0) - P_BA(0) psi P_AB(0),  x_B = x_B(0) + P_BA(0) theta.
// A sighting outside A makes its states join A, exactly and in O(n |A|): the stored P_BB is
// still that of activation, so its columns extend the basis P_BA(0). Only when A would
// outgrow max_active_landmarks does one O(n^2 |A|) global update fold the postponed updates
// into the stored matrix (and the next update starts a new A); every reader returns the
// current values without it.
class GaussianState {
 public:
  GaussianState(const Pose2& pose, const Eigen::Matrix3d& pose_cov);
  // A state with exactly this mean and covariance (3 + 2 k states) and these landmark ids
  // (k of them): for tests and tools that start from given moments.
  GaussianState(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov,
                const std::vector<int>& landmark_ids);

  int dim() const { return dim_; }
  int landmark_count() const { return static_cast<int>(ids_.size()); }
  // Slot of a mapped landmark, or -1. Its state index is 3 + 2 * slot.
  int slot_of(int landmark_id) const;
  int id_at(int slot) const { return ids_[slot]; }
  static int index_of_slot(int slot) { return 3 + 2 * slot; }

  // Current values, whatever the filter postpones.
  Eigen::VectorXd mean() const;
  double mean_at(int i) const;
  Pose2 pose() const { return mean_.head<3>(); }
  Eigen::Vector2d landmark_mean(int slot) const;
  double cov(int i, int j) const;
  Eigen::Matrix3d pose_cov() const;
  Eigen::Matrix2d landmark_cov(int slot) const;
  // Full columns P(:, idx), dim x idx.size().
  Eigen::MatrixXd columns(const std::vector<int>& idx) const;
  // P(idx, idx).
  Eigen::MatrixXd block(const std::vector<int>& idx) const;

  // Prediction of the robot part: the pose and its covariance are replaced, the
  // robot-landmark cross covariances become P_mr * G^T (G: d pose' / d pose, analytic for
  // the EKF, statistically linearized for the UKF). Landmarks do not move: O(n), or O(|A|)
  // while compressed.
  void predict(const Pose2& pose, const Eigen::Matrix3d& pose_cov, const Eigen::Matrix3d& G);

  // Kalman update with a measurement that depends on the states idx (robot first: idx
  // starts with 0, 1, 2) through H (m x idx.size(): z ~ H x_idx, exact for the EKF, the
  // statistical linearization for the UKF), with innovation covariance S and innovation nu
  // (angles already wrapped): C = P(:, idx) H^T, x += C S^-1 nu, P -= C S^-1 C^T.
  // Fails, changing nothing, when S is not positive definite; fails after the update when
  // the result is not finite or a variance is no longer positive.
  Status update(const std::vector<int>& idx, const Eigen::MatrixXd& H, const Eigen::MatrixXd& S,
                const Eigen::VectorXd& nu);

  // Appends a landmark with its mean and covariance, correlated with the state through the
  // pose: Cov(m, x_j) = J_pose P(pose, j) for every landmark j, and Cov(m, pose) =
  // cross_pose (J_pose P_rr for the EKF; the sigma points' exact value for the UKF).
  // May first fold a compressed state (when the active set is full), which can fail.
  Status add_landmark(int landmark_id, const Eigen::Vector2d& mean_m, const Eigen::Matrix2d& cov_m2,
                      const Eigen::Matrix<double, 2, 3>& J_pose,
                      const Eigen::Matrix<double, 2, 3>& cross_pose);

  // Marginalizes these landmarks out (pruning): their rows and columns leave the
  // mean and covariance, the others keep their values and order (slots shift down). A
  // compressed state is first folded by the global update, which can fail. Unknown ids are
  // ignored.
  Status remove_landmarks(const std::vector<int>& landmark_ids);
  // Folds the compressed filter's postponed updates into the stored state now (no-op when
  // dense): what removal needs, and tests that compare against the folded values.
  Status fold_postponed() { return compressed() ? global_update() : Status::ok(); }

  // Reserves storage for this many landmarks in all (benchmarks, known map sizes).
  void reserve_landmarks(int count);

  // Threads for the covariance update of large maps (1 or 2; results do not depend on it).
  void set_threads(int threads) { threads_ = threads; }

  // When and how widely the compressed filter postpones.
  struct Compression {
    // It runs from this state dimension up (below, a dense update is cheaper than the
    // bookkeeping); a huge value turns it off.
    int min_dim = 400;
    // Landmarks at most this many times as far from the robot as the farthest one sighted
    // join the active set when it is chosen, nearest first ...
    double radius_factor = 1.5;
    // ... up to this many besides the sighted ones (none by default: a landmark sighted
    // later joins at O(n |A|), while every member costs every step O(|A|) more) ...
    int max_near_landmarks = 0;
    // ... and landmarks started later or sighted outside it join it up to this size; one
    // more first folds the postponed updates in.
    int max_active_landmarks = 100;
  };
  void set_compression(const Compression& c) { compression_ = c; }
  const Compression& compression() const { return compression_; }
  // Global updates so far (for tests and benchmarks).
  int global_update_count() const { return global_updates_; }
  bool compressed() const { return !active_.empty(); }
  int active_dim() const { return static_cast<int>(active_.size()); }

 private:
  // Below this state size a second thread costs more than it saves.
  static constexpr int kParallelMinDim = 600;

  void grow_to(int capacity);
  // While compressed: psi P_BA(0)(j, :)^T for j in B (empty for j in A), and cov(i, j) from it.
  Eigen::VectorXd psi_times_row(int j) const;
  double cov(int i, int j, const Eigen::VectorXd& psi_row_j) const;
  // P -= W W^T on the lower triangle of the stored matrix (W: dim rows or more).
  void lower_downdate(const Eigen::MatrixXd& W);
  void set_stored(int i, int j, double v) { (i >= j ? cov_(i, j) : cov_(j, i)) = v; }
  double stored(int i, int j) const { return i >= j ? cov_(i, j) : cov_(j, i); }
  Status check_variances(const Eigen::Ref<const Eigen::VectorXd>& variances,
                         const std::vector<int>* index) const;

  Status dense_update(const std::vector<int>& idx, const Eigen::MatrixXd& H,
                      const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::VectorXd& nu);
  Status active_update(const std::vector<int>& idx, const Eigen::MatrixXd& H,
                       const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::VectorXd& nu);
  bool all_active(const std::vector<int>& idx) const;
  // Moves the states of idx outside A into A, exactly and without folding, unless A would
  // outgrow max_active_landmarks (then false, nothing changed). O(n |J| + |A|^2 |J|).
  bool extend_active(const std::vector<int>& idx);
  // Folds the accumulated updates into the stored mean and covariance; ends compression.
  Status global_update();
  // Starts compression with the robot, the landmarks of idx and those near the robot.
  void activate(const std::vector<int>& idx);

  int threads_ = 2;

  int dim_ = 3;
  Eigen::VectorXd mean_;  // A: current; B: as of the last global update
  Eigen::MatrixXd cov_;   // capacity x capacity; the lower triangle of the top-left dim_ block
  std::vector<int> ids_;
  std::unordered_map<int, int> slot_by_id_;

  // Compressed filter (empty active_: dense).
  Compression compression_;
  int global_updates_ = 0;
  std::vector<int> active_;      // state indices of A, robot first
  std::vector<int> active_pos_;  // per state index: its position in A, or -1
  Eigen::MatrixXd P_AA_;         // current, full symmetric
  Eigen::MatrixXd P_BA0_;        // capacity x |A|: P(B, A) at activation; zero rows for A
  Eigen::MatrixXd phi_;          // |A| x |A|
  Eigen::MatrixXd psi_;          // |A| x |A|, symmetric
  Eigen::VectorXd theta_;        // |A|
};

}  // namespace slamlab
