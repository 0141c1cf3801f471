#include "core/gaussian_state.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>
#include <thread>

#include "core/angles.hpp"

namespace slamlab {

GaussianState::GaussianState(const Pose2& pose, const Eigen::Matrix3d& pose_cov) {
  grow_to(3);
  mean_.head<3>() = pose;
  mean_(2) = wrap_angle(mean_(2));
  cov_.topLeftCorner<3, 3>() = pose_cov;
}

int GaussianState::slot_of(int landmark_id) const {
  auto it = slot_by_id_.find(landmark_id);
  return it == slot_by_id_.end() ? -1 : it->second;
}

Eigen::Matrix3d GaussianState::pose_cov() const {
  Eigen::Matrix3d p;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p(i, j) = cov(i, j);
  return p;
}

Eigen::Matrix2d GaussianState::landmark_cov(int slot) const {
  const int k = index_of_slot(slot);
  Eigen::Matrix2d p;
  p << cov_(k, k), cov_(k + 1, k), cov_(k + 1, k), cov_(k + 1, k + 1);
  return p;
}

Eigen::MatrixXd GaussianState::columns(const std::vector<int>& idx) const {
  Eigen::MatrixXd out(dim_, static_cast<Eigen::Index>(idx.size()));
  for (std::size_t c = 0; c < idx.size(); ++c) {
    const int j = idx[c];
    // Rows above the diagonal live in row j of the lower triangle.
    out.col(c).head(j) = cov_.row(j).head(j).transpose();
    out.col(c).tail(dim_ - j) = cov_.col(j).segment(j, dim_ - j);
  }
  return out;
}

Eigen::MatrixXd GaussianState::block(const std::vector<int>& idx) const {
  const auto k = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd out(k, k);
  for (Eigen::Index r = 0; r < k; ++r)
    for (Eigen::Index c = 0; c < k; ++c) out(r, c) = cov(idx[r], idx[c]);
  return out;
}

void GaussianState::predict(const Pose2& pose, const Eigen::Matrix3d& pose_cov,
                            const Eigen::Matrix3d& G) {
  mean_.head<3>() = pose;
  mean_(2) = wrap_angle(mean_(2));
  const Eigen::Matrix3d symmetric = 0.5 * (pose_cov + pose_cov.transpose());
  cov_.topLeftCorner<3, 3>() = symmetric;
  const int map_dim = dim_ - 3;
  if (map_dim > 0) {
    // The landmark-robot block sits below the robot block in the lower triangle.
    auto cross = cov_.block(3, 0, map_dim, 3);
    cross = (cross * G.transpose()).eval();
  }
}

Status GaussianState::update(const Eigen::MatrixXd& C, const Eigen::MatrixXd& S,
                             const Eigen::VectorXd& nu) {
  Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (S + S.transpose()));
  if (llt.info() != Eigen::Success) {
    return Status::failure("innovation covariance is not positive definite");
  }
  // W = C L^-T; then K nu = W L^-1 nu and K S K^T = W W^T.
  const Eigen::MatrixXd Wt = llt.matrixL().solve(C.transpose());
  const Eigen::VectorXd whitened_nu = llt.matrixL().solve(nu);
  mean_.head(dim_).noalias() += Wt.transpose() * whitened_nu;
  mean_(2) = wrap_angle(mean_(2));
  lower_downdate(Wt.transpose());

  if (!mean_.head(dim_).allFinite()) return Status::failure("state mean is not finite");
  for (int i = 0; i < dim_; ++i) {
    if (!(cov_(i, i) >= 0.0)) {  // zero is valid: a quantity known exactly
      return Status::failure("covariance lost positive definiteness (variance of state " +
                             std::to_string(i) + " is " + std::to_string(cov_(i, i)) + ")");
    }
  }
  return Status::ok();
}

void GaussianState::lower_downdate(const Eigen::MatrixXd& W) {
  // P -= W W^T on the lower triangle, as GEMMs over column panels: panel j gets rows
  // j0.. of the columns j0..j0+w. Those GEMMs run at the speed of the machine's best
  // kernel, and panels are independent, so two threads share them. The partition depends on
  // the dimension only, never on the thread count, so results are the same bit for bit.
  const int n = dim_;
  const int panels = (n + kPanelWidth - 1) / kPanelWidth;
  auto run_panels = [&](int first, int stride) {
    for (int p = first; p < panels; p += stride) {
      const int j0 = p * kPanelWidth;
      const int w = std::min(kPanelWidth, n - j0);
      // Also writes the upper part of the diagonal block, which is never read.
      cov_.block(j0, j0, n - j0, w).noalias() -= W.middleRows(j0, n - j0) * W.middleRows(j0, w).transpose();
    }
  };
  if (n < kParallelMinDim || threads_ < 2) {
    run_panels(0, 1);
    return;
  }
  // Panels alternate between the threads; the lower trapezoid's work shrinks with j0, so
  // interleaving balances it better than halves would.
  std::thread helper(run_panels, 1, 2);
  run_panels(0, 2);
  helper.join();
}

void GaussianState::add_landmark(int landmark_id, const Eigen::Vector2d& mean_m,
                                 const Eigen::Matrix2d& cov_m2, const Eigen::MatrixXd& cross) {
  const int k = dim_;
  if (k + 2 > cov_.rows()) grow_to(std::max(k + 2, static_cast<int>(1.5 * cov_.rows()) + 2));
  mean_.segment<2>(k) = mean_m;
  cov_.block(k, 0, 2, k) = cross;
  cov_(k, k) = cov_m2(0, 0);
  cov_(k + 1, k) = 0.5 * (cov_m2(1, 0) + cov_m2(0, 1));
  cov_(k + 1, k + 1) = cov_m2(1, 1);
  slot_by_id_[landmark_id] = static_cast<int>(ids_.size());
  ids_.push_back(landmark_id);
  dim_ += 2;
}

void GaussianState::reserve_landmarks(int count) {
  const int needed = 3 + 2 * count;
  if (needed > cov_.rows()) grow_to(needed);
  ids_.reserve(static_cast<std::size_t>(count));
}

void GaussianState::grow_to(int capacity) {
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(capacity);
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(capacity, capacity);
  if (mean_.size() > 0) {
    mean.head(dim_) = mean_.head(dim_);
    cov.topLeftCorner(dim_, dim_).triangularView<Eigen::Lower>() =
        cov_.topLeftCorner(dim_, dim_);
  }
  mean_.swap(mean);
  cov_.swap(cov);
}

}  // namespace slamlab
