#include "core/gaussian_state.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>
#include <thread>
#include <utility>

#include "core/angles.hpp"

namespace slamlab {

GaussianState::GaussianState(const Pose2& pose, const Eigen::Matrix3d& pose_cov) {
  grow_to(3);
  mean_.head<3>() = pose;
  mean_(2) = wrap_angle(mean_(2));
  cov_.topLeftCorner<3, 3>() = pose_cov;
}

GaussianState::GaussianState(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov,
                             const std::vector<int>& landmark_ids) {
  const auto n = static_cast<int>(mean.size());
  grow_to(n);
  mean_ = mean;
  mean_(2) = wrap_angle(mean_(2));
  cov_.triangularView<Eigen::Lower>() = 0.5 * (cov + cov.transpose());
  dim_ = n;
  for (int id : landmark_ids) {
    slot_by_id_[id] = static_cast<int>(ids_.size());
    ids_.push_back(id);
  }
}

int GaussianState::slot_of(int landmark_id) const {
  auto it = slot_by_id_.find(landmark_id);
  return it == slot_by_id_.end() ? -1 : it->second;
}

// ---------------------------------------------------------------------------------------
// Readers: the stored values, corrected by the postponed global update while compressed.

Eigen::VectorXd GaussianState::mean() const {
  Eigen::VectorXd m = mean_.head(dim_);
  if (compressed()) m.noalias() += P_BA0_.topRows(dim_) * theta_;  // zero rows for A
  return m;
}

double GaussianState::mean_at(int i) const {
  if (!compressed() || active_pos_[i] >= 0) return mean_(i);
  return mean_(i) + P_BA0_.row(i).dot(theta_);
}

Eigen::Vector2d GaussianState::landmark_mean(int slot) const {
  const int k = index_of_slot(slot);
  return Eigen::Vector2d(mean_at(k), mean_at(k + 1));
}

double GaussianState::cov(int i, int j) const {
  if (!compressed()) return stored(i, j);
  const int a = active_pos_[i], b = active_pos_[j];
  if (a >= 0 && b >= 0) return P_AA_(a, b);
  // P_BA = P_BA(0) phi^T.
  if (b >= 0) return P_BA0_.row(i).dot(phi_.row(b));
  if (a >= 0) return P_BA0_.row(j).dot(phi_.row(a));
  return stored(i, j) - P_BA0_.row(i).dot(psi_ * P_BA0_.row(j).transpose());
}

Eigen::VectorXd GaussianState::psi_times_row(int j) const {
  if (active_pos_[j] >= 0) return Eigen::VectorXd();
  return psi_ * P_BA0_.row(j).transpose();
}

// The same value as cov(i, j), bit for bit, with psi P_BA(0)(j, :)^T computed once per
// column by the caller: readers of many entries of one column otherwise repeat that
// |A| x |A| product per entry, which dominated long replays.
double GaussianState::cov(int i, int j, const Eigen::VectorXd& psi_row_j) const {
  const int a = active_pos_[i], b = active_pos_[j];
  if (a >= 0 && b >= 0) return P_AA_(a, b);
  if (b >= 0) return P_BA0_.row(i).dot(phi_.row(b));
  if (a >= 0) return P_BA0_.row(j).dot(phi_.row(a));
  return stored(i, j) - P_BA0_.row(i).dot(psi_row_j);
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
  p << cov(k, k), cov(k + 1, k), cov(k + 1, k), cov(k + 1, k + 1);
  return p;
}

Eigen::MatrixXd GaussianState::columns(const std::vector<int>& idx) const {
  const auto k = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd out(dim_, k);
  if (compressed()) {
    for (Eigen::Index c = 0; c < k; ++c) {
      const int j = idx[static_cast<std::size_t>(c)];
      const Eigen::VectorXd psi_row_j = psi_times_row(j);
      for (int i = 0; i < dim_; ++i) out(i, c) = cov(i, j, psi_row_j);
    }
    return out;
  }
  for (Eigen::Index c = 0; c < k; ++c) {
    const int j = idx[static_cast<std::size_t>(c)];
    out.col(c).tail(dim_ - j) = cov_.col(j).segment(j, dim_ - j);
  }
  // Rows above the diagonal live in row j of the lower triangle: gathered one column of the
  // stored matrix at a time, since reading along its rows (a page apart at 2000 states)
  // misses the TLB at every entry and made activating a large map cost several passes.
  for (int i = 0; i < dim_; ++i) {
    for (Eigen::Index c = 0; c < k; ++c) {
      const int j = idx[static_cast<std::size_t>(c)];
      if (i < j) out(i, c) = cov_(j, i);
    }
  }
  return out;
}

Eigen::MatrixXd GaussianState::block(const std::vector<int>& idx) const {
  const auto k = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd out(k, k);
  if (!compressed()) {
    for (Eigen::Index r = 0; r < k; ++r)
      for (Eigen::Index c = 0; c < k; ++c) out(r, c) = stored(idx[r], idx[c]);
    return out;
  }
  for (Eigen::Index c = 0; c < k; ++c) {
    const Eigen::VectorXd psi_row_j = psi_times_row(idx[c]);
    for (Eigen::Index r = 0; r < k; ++r) out(r, c) = cov(idx[r], idx[c], psi_row_j);
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Prediction and update

void GaussianState::predict(const Pose2& pose, const Eigen::Matrix3d& pose_cov,
                            const Eigen::Matrix3d& G) {
  mean_.head<3>() = pose;
  mean_(2) = wrap_angle(mean_(2));
  const Eigen::Matrix3d symmetric = 0.5 * (pose_cov + pose_cov.transpose());
  if (compressed()) {
    // The robot is the first three states of A; P_rB = G P_rB becomes phi_r = G phi_r.
    const auto na = static_cast<Eigen::Index>(active_.size());
    P_AA_.topLeftCorner<3, 3>() = symmetric;
    if (na > 3) {
      auto robot_rows = P_AA_.block(0, 3, 3, na - 3);
      robot_rows = (G * robot_rows).eval();
      P_AA_.block(3, 0, na - 3, 3) = robot_rows.transpose();
    }
    phi_.topRows<3>() = (G * phi_.topRows<3>()).eval();
    return;
  }
  cov_.topLeftCorner<3, 3>() = symmetric;
  const int map_dim = dim_ - 3;
  if (map_dim > 0) {
    // The landmark-robot block sits below the robot block in the lower triangle.
    auto cross = cov_.block(3, 0, map_dim, 3);
    cross = (cross * G.transpose()).eval();
  }
}

Status GaussianState::update(const std::vector<int>& idx, const Eigen::MatrixXd& H,
                             const Eigen::MatrixXd& S, const Eigen::VectorXd& nu) {
  Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (S + S.transpose()));
  if (llt.info() != Eigen::Success) {
    return Status::failure("innovation covariance is not positive definite");
  }
  if (compressed() && !all_active(idx) && !extend_active(idx)) {
    if (Status s = global_update(); !s) return s;
  }
  if (!compressed() && dim_ >= compression_.min_dim) activate(idx);
  return compressed() ? active_update(idx, H, llt, nu) : dense_update(idx, H, llt, nu);
}

Status GaussianState::dense_update(const std::vector<int>& idx, const Eigen::MatrixXd& H,
                                   const Eigen::LLT<Eigen::MatrixXd>& llt,
                                   const Eigen::VectorXd& nu) {
  // With S = L L^T and C = P H^T: W = C L^-T, then K nu = W L^-1 nu and K S K^T = W W^T.
  // H touches idx.size() = d of the state's columns, so W = P(:, idx) (L^-1 H)^T is one
  // n x d x m product, never O(n^2 m); whitening H (m x d) first spares the triangular
  // solve against all n rows of C, which cost more than the product.
  const Eigen::MatrixXd whitened_H = llt.matrixL().solve(H);
  const Eigen::MatrixXd W = columns(idx) * whitened_H.transpose();
  const Eigen::VectorXd whitened_nu = llt.matrixL().solve(nu);
  mean_.head(dim_).noalias() += W * whitened_nu;
  mean_(2) = wrap_angle(mean_(2));
  lower_downdate(W);
  if (!mean_.head(dim_).allFinite()) return Status::failure("state mean is not finite");
  return check_variances(cov_.diagonal().head(dim_), nullptr);
}

Status GaussianState::active_update(const std::vector<int>& idx, const Eigen::MatrixXd& H,
                                    const Eigen::LLT<Eigen::MatrixXd>& llt,
                                    const Eigen::VectorXd& nu) {
  const auto na = static_cast<Eigen::Index>(active_.size());
  std::vector<int> pos(idx.size());
  for (std::size_t c = 0; c < idx.size(); ++c) pos[c] = active_pos_[idx[c]];
  // Inside A this is the dense update; C_A = P_A,idx H^T.
  const Eigen::MatrixXd C_A = P_AA_(Eigen::all, pos) * H.transpose();
  const Eigen::MatrixXd Wt = llt.matrixL().solve(C_A.transpose());  // m x |A|
  const Eigen::VectorXd whitened_nu = llt.matrixL().solve(nu);
  const Eigen::VectorXd dx = Wt.transpose() * whitened_nu;
  for (Eigen::Index k = 0; k < na; ++k) mean_(active_[static_cast<std::size_t>(k)]) += dx(k);
  mean_(2) = wrap_angle(mean_(2));
  P_AA_.selfadjointView<Eigen::Lower>().rankUpdate(Wt.transpose(), -1.0);
  P_AA_.triangularView<Eigen::StrictlyUpper>() = P_AA_.transpose();
  if (dim_ > na) {
    // The rest of the map, postponed (Guivant and Nebot 2001, eq. 14-17): with Y =
    // L^-1 H_A phi, psi += Y^T Y, theta += Y^T L^-1 nu, phi -= K_A H_A phi = W^T Y.
    const Eigen::MatrixXd Y = llt.matrixL().solve(H * phi_(pos, Eigen::all));
    psi_.selfadjointView<Eigen::Lower>().rankUpdate(Y.transpose(), 1.0);
    psi_.triangularView<Eigen::StrictlyUpper>() = psi_.transpose();
    theta_.noalias() += Y.transpose() * whitened_nu;
    phi_.noalias() -= Wt.transpose() * Y;
  }
  if (!dx.allFinite() || !P_AA_.allFinite()) return Status::failure("state mean is not finite");
  return check_variances(P_AA_.diagonal(), &active_);
}

Status GaussianState::check_variances(const Eigen::Ref<const Eigen::VectorXd>& variances,
                                      const std::vector<int>* index) const {
  for (Eigen::Index i = 0; i < variances.size(); ++i) {
    if (!(variances(i) >= 0.0)) {  // zero is valid: a quantity known exactly
      const int state = index ? (*index)[static_cast<std::size_t>(i)] : static_cast<int>(i);
      return Status::failure("covariance lost positive definiteness (variance of state " +
                             std::to_string(state) + " is " + std::to_string(variances(i)) + ")");
    }
  }
  return Status::ok();
}

void GaussianState::lower_downdate(const Eigen::MatrixXd& W) {
  // P -= W W^T on the lower triangle by Eigen's blocked symmetric rank-k kernel (SYRK):
  // the triangle's flops only, at the speed of its GEMM kernel (bench_slam's
  // BM_RankUpdateFloor is this call on the whole triangle). From kParallelMinDim on, the
  // triangle splits at column c into the columns left of c (a triangle and the rectangle
  // below it) and the triangle right of c, of equal work: (n - c)^2 = n^2 / 2. The split
  // depends on the dimension only, never on the thread count, so results are the same bit
  // for bit with one thread or two.
  const int n = dim_;
  if (n < kParallelMinDim) {
    cov_.topLeftCorner(n, n).selfadjointView<Eigen::Lower>().rankUpdate(W.topRows(n), -1.0);
    return;
  }
  const int c = static_cast<int>(n - std::lround(n / std::sqrt(2.0)));
  auto left = [&] {
    cov_.topLeftCorner(c, c).selfadjointView<Eigen::Lower>().rankUpdate(W.topRows(c), -1.0);
    cov_.block(c, 0, n - c, c).noalias() -= W.middleRows(c, n - c) * W.topRows(c).transpose();
  };
  auto right = [&] {
    cov_.block(c, c, n - c, n - c)
        .selfadjointView<Eigen::Lower>()
        .rankUpdate(W.middleRows(c, n - c), -1.0);
  };
  if (threads_ < 2) {
    left();
    right();
    return;
  }
  std::thread helper(right);
  left();
  helper.join();
}

// ---------------------------------------------------------------------------------------
// The compressed filter's bookkeeping

bool GaussianState::all_active(const std::vector<int>& idx) const {
  return std::all_of(idx.begin(), idx.end(), [&](int i) { return active_pos_[i] >= 0; });
}

void GaussianState::activate(const std::vector<int>& idx) {
  // The landmarks sighted now, and those about as near the robot: while the robot stays
  // among them, no update needs the rest of the map.
  const Eigen::Vector2d robot = mean_.head<2>();
  std::vector<char> chosen(ids_.size(), 0);
  int chosen_count = 0;
  double sighted_range_m = 0.0;
  for (int i : idx) {
    if (i < 3 || (i - 3) % 2) continue;
    const int slot = (i - 3) / 2;
    if (!chosen[slot]) ++chosen_count;
    chosen[slot] = 1;
    sighted_range_m = std::max(sighted_range_m, (mean_.segment<2>(i) - robot).norm());
  }
  const double radius_m = compression_.radius_factor * sighted_range_m;
  std::vector<std::pair<double, int>> near;
  for (int slot = 0; slot < landmark_count(); ++slot) {
    if (chosen[slot]) continue;
    const double d = (mean_.segment<2>(index_of_slot(slot)) - robot).norm();
    if (d <= radius_m) near.emplace_back(d, slot);
  }
  std::sort(near.begin(), near.end());
  int near_count = 0;
  for (const auto& [d, slot] : near) {
    if (near_count++ >= compression_.max_near_landmarks) break;
    chosen[slot] = 1;
    ++chosen_count;
  }
  if (chosen_count == landmark_count()) return;  // nothing to postpone: stay dense

  std::vector<int> a{0, 1, 2};
  for (int slot = 0; slot < landmark_count(); ++slot) {
    if (!chosen[slot]) continue;
    a.push_back(index_of_slot(slot));
    a.push_back(index_of_slot(slot) + 1);
  }
  const auto na = static_cast<Eigen::Index>(a.size());
  const Eigen::MatrixXd cols = columns(a);  // still dense: the stored, current values
  P_AA_ = cols(a, Eigen::all);
  P_BA0_ = Eigen::MatrixXd::Zero(cov_.rows(), na);
  P_BA0_.topRows(dim_) = cols;
  for (int i : a) P_BA0_.row(i).setZero();
  phi_ = Eigen::MatrixXd::Identity(na, na);
  psi_ = Eigen::MatrixXd::Zero(na, na);
  theta_ = Eigen::VectorXd::Zero(na);
  active_pos_.assign(static_cast<std::size_t>(dim_), -1);
  for (Eigen::Index k = 0; k < na; ++k)
    active_pos_[a[static_cast<std::size_t>(k)]] = static_cast<int>(k);
  active_ = std::move(a);
}

bool GaussianState::extend_active(const std::vector<int>& idx) {
  std::vector<int> joining;  // J: the states of idx outside A
  for (int i : idx) {
    if (active_pos_[i] < 0 && std::find(joining.begin(), joining.end(), i) == joining.end())
      joining.push_back(i);
  }
  const auto na = static_cast<Eigen::Index>(active_.size());
  const auto nj = static_cast<Eigen::Index>(joining.size());
  if (na + nj > 3 + 2 * compression_.max_active_landmarks) return false;
  // J leaves B for A. The stored P(B, B) has not changed since activation, so the stored
  // columns P(B', J) extend the basis P_BA(0), and with
  //   phi' = [phi 0; -P_JA(0) psi I],  psi' = [psi 0; 0 0],  theta' = [theta; 0]
  // the postponed corrections of B' = B \ J are unchanged, while P_B'J = P_B'J(0) -
  // P_B'A(0) psi P_AJ(0) is their current value: the state stays exact without folding.
  const Eigen::MatrixXd P_JA0 = P_BA0_(joining, Eigen::all);
  const Eigen::MatrixXd M = P_JA0 * psi_;
  const Eigen::MatrixXd P_JA = P_JA0 * phi_.transpose();
  Eigen::MatrixXd P_JJ(nj, nj);
  for (Eigen::Index r = 0; r < nj; ++r)
    for (Eigen::Index c = 0; c < nj; ++c)
      P_JJ(r, c) =
          stored(joining[static_cast<std::size_t>(r)], joining[static_cast<std::size_t>(c)]) -
          M.row(r).dot(P_JA0.row(c));
  const Eigen::VectorXd x_J = P_JA0 * theta_;
  for (Eigen::Index r = 0; r < nj; ++r) mean_(joining[static_cast<std::size_t>(r)]) += x_J(r);

  const Eigen::Index nb = na + nj;
  P_AA_.conservativeResize(nb, nb);
  P_AA_.bottomLeftCorner(nj, na) = P_JA;
  P_AA_.topRightCorner(na, nj) = P_JA.transpose();
  P_AA_.bottomRightCorner(nj, nj) = 0.5 * (P_JJ + P_JJ.transpose());
  for (Eigen::Index r = 0; r < nj; ++r) {
    const int i = joining[static_cast<std::size_t>(r)];
    active_pos_[static_cast<std::size_t>(i)] = static_cast<int>(na + r);
    active_.push_back(i);
  }
  P_BA0_.conservativeResize(Eigen::NoChange, nb);
  for (Eigen::Index c = 0; c < nj; ++c) {
    const int j = joining[static_cast<std::size_t>(c)];
    auto col = P_BA0_.col(na + c);
    // Rows above the diagonal live in row j of the lower triangle.
    col.head(j) = cov_.row(j).head(j).transpose();
    col.segment(j, dim_ - j) = cov_.col(j).segment(j, dim_ - j);
    col.tail(P_BA0_.rows() - dim_).setZero();
  }
  for (int i : active_) P_BA0_.row(i).setZero();  // zero rows for A', as the readers need
  phi_.conservativeResize(nb, nb);
  phi_.rightCols(nj).setZero();
  phi_.bottomLeftCorner(nj, na) = -M;
  phi_.bottomRightCorner(nj, nj).setIdentity();
  psi_.conservativeResize(nb, nb);
  psi_.rightCols(nj).setZero();
  psi_.bottomRows(nj).setZero();
  theta_.conservativeResize(nb);
  theta_.tail(nj).setZero();
  return true;
}

Status GaussianState::global_update() {
  const auto na = static_cast<Eigen::Index>(active_.size());
  if (dim_ > na) {
    const auto P_BA0 = P_BA0_.topRows(dim_);  // zero rows for A, so A is left alone
    mean_.head(dim_).noalias() += P_BA0 * theta_;
    // P_BB -= P_BA0 psi P_AB0 as a rank-r update, r = rank(psi) <= the measurement rows
    // since activation: a global update soon after one costs no more than a dense update.
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(psi_);
    if (eigen.info() != Eigen::Success) {
      return Status::failure(
          "global update: eigendecomposition of the postponed information failed");
    }
    const Eigen::VectorXd lambda = eigen.eigenvalues();
    const double floor = 1e-14 * std::max(0.0, lambda.maxCoeff());
    std::vector<Eigen::Index> kept;
    for (Eigen::Index k = 0; k < lambda.size(); ++k) {
      if (lambda(k) > floor) kept.push_back(k);
    }
    Eigen::MatrixXd V(na, static_cast<Eigen::Index>(kept.size()));
    for (std::size_t c = 0; c < kept.size(); ++c) {
      V.col(static_cast<Eigen::Index>(c)) =
          eigen.eigenvectors().col(kept[c]) * std::sqrt(lambda(kept[c]));
    }
    const Eigen::MatrixXd W = P_BA0 * V;
    lower_downdate(W);
    const Eigen::MatrixXd cross = P_BA0 * phi_.transpose();  // the current P(B, A)
    for (Eigen::Index k = 0; k < na; ++k) {
      const int j = active_[static_cast<std::size_t>(k)];
      for (int i = 0; i < dim_; ++i) {
        if (active_pos_[i] < 0) set_stored(i, j, cross(i, k));
      }
    }
  }
  for (Eigen::Index a = 0; a < na; ++a)
    for (Eigen::Index b = 0; b <= a; ++b)
      set_stored(active_[static_cast<std::size_t>(a)], active_[static_cast<std::size_t>(b)],
                 P_AA_(a, b));
  active_.clear();
  active_pos_.clear();
  P_AA_.resize(0, 0);
  P_BA0_.resize(0, 0);
  phi_.resize(0, 0);
  psi_.resize(0, 0);
  theta_.resize(0);
  ++global_updates_;
  if (!mean_.head(dim_).allFinite()) return Status::failure("state mean is not finite");
  return check_variances(cov_.diagonal().head(dim_), nullptr);
}

Status GaussianState::add_landmark(int landmark_id, const Eigen::Vector2d& mean_m,
                                   const Eigen::Matrix2d& cov_m2,
                                   const Eigen::Matrix<double, 2, 3>& J_pose,
                                   const Eigen::Matrix<double, 2, 3>& cross_pose) {
  if (compressed() && active_dim() + 2 > 3 + 2 * compression_.max_active_landmarks) {
    if (Status s = global_update(); !s) return s;
  }
  const int k = dim_;
  if (k + 2 > cov_.rows()) grow_to(std::max(k + 2, static_cast<int>(1.5 * cov_.rows()) + 2));
  mean_.segment<2>(k) = mean_m;
  const Eigen::Matrix2d cov_sym = 0.5 * (cov_m2 + cov_m2.transpose());
  if (compressed()) {
    // The new landmark joins A: its current cross covariances are J_pose P(pose, :), and
    // extending phi with the identity (psi, theta with zeros) keeps the postponed
    // corrections of B valid.
    const auto na = static_cast<Eigen::Index>(active_.size());
    const Eigen::MatrixXd cross_B =  // dim x 2; zero rows for A
        P_BA0_.topRows(dim_) * (J_pose * phi_.topRows<3>()).transpose();
    Eigen::MatrixXd cross_A = J_pose * P_AA_.topRows<3>();  // 2 x |A|
    cross_A.leftCols<3>() = cross_pose;
    P_AA_.conservativeResize(na + 2, na + 2);
    P_AA_.bottomLeftCorner(2, na) = cross_A;
    P_AA_.topRightCorner(na, 2) = cross_A.transpose();
    P_AA_.bottomRightCorner<2, 2>() = cov_sym;
    P_BA0_.conservativeResize(Eigen::NoChange, na + 2);
    P_BA0_.rightCols<2>().setZero();
    P_BA0_.block(0, na, dim_, 2) = cross_B;
    phi_.conservativeResize(na + 2, na + 2);
    phi_.rightCols<2>().setZero();
    phi_.bottomRows<2>().setZero();
    phi_.bottomRightCorner<2, 2>().setIdentity();
    psi_.conservativeResize(na + 2, na + 2);
    psi_.rightCols<2>().setZero();
    psi_.bottomRows<2>().setZero();
    theta_.conservativeResize(na + 2);
    theta_.tail<2>().setZero();
    active_.push_back(k);
    active_.push_back(k + 1);
    active_pos_.push_back(static_cast<int>(na));
    active_pos_.push_back(static_cast<int>(na) + 1);
  } else {
    Eigen::MatrixXd cross = J_pose * columns({0, 1, 2}).transpose();
    cross.leftCols<3>() = cross_pose;
    cov_.block(k, 0, 2, k) = cross;
    cov_(k, k) = cov_sym(0, 0);
    cov_(k + 1, k) = cov_sym(1, 0);
    cov_(k + 1, k + 1) = cov_sym(1, 1);
  }
  slot_by_id_[landmark_id] = static_cast<int>(ids_.size());
  ids_.push_back(landmark_id);
  dim_ += 2;
  return Status::ok();
}

Status GaussianState::remove_landmarks(const std::vector<int>& landmark_ids) {
  std::vector<char> removed(ids_.size(), 0);
  bool any = false;
  for (int id : landmark_ids) {
    const int slot = slot_of(id);
    if (slot >= 0) removed[static_cast<std::size_t>(slot)] = 1, any = true;
  }
  if (!any) return Status::ok();
  // Marginalizing a Gaussian is dropping rows and columns, but only of the current values:
  // the postponed updates of B are folded first.
  if (Status s = fold_postponed(); !s) return s;
  std::vector<int> keep{0, 1, 2};
  std::vector<int> kept_ids;
  for (std::size_t slot = 0; slot < ids_.size(); ++slot) {
    if (removed[slot]) continue;
    keep.push_back(index_of_slot(static_cast<int>(slot)));
    keep.push_back(index_of_slot(static_cast<int>(slot)) + 1);
    kept_ids.push_back(ids_[slot]);
  }
  const auto n = static_cast<Eigen::Index>(keep.size());
  // keep is ascending, so entry (r, c) moves to (r', c') with r' <= r and c' <= c: copying in
  // column order, then row order, never reads an entry already overwritten.
  for (Eigen::Index c = 0; c < n; ++c) {
    for (Eigen::Index r = c; r < n; ++r)
      cov_(r, c) = cov_(keep[static_cast<std::size_t>(r)], keep[static_cast<std::size_t>(c)]);
    mean_(c) = mean_(keep[static_cast<std::size_t>(c)]);
  }
  dim_ = static_cast<int>(n);
  ids_ = std::move(kept_ids);
  slot_by_id_.clear();
  for (std::size_t slot = 0; slot < ids_.size(); ++slot)
    slot_by_id_[ids_[slot]] = static_cast<int>(slot);
  return Status::ok();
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
    cov.topLeftCorner(dim_, dim_).triangularView<Eigen::Lower>() = cov_.topLeftCorner(dim_, dim_);
  }
  mean_.swap(mean);
  cov_.swap(cov);
  if (compressed()) {
    Eigen::MatrixXd P_BA0 = Eigen::MatrixXd::Zero(capacity, P_BA0_.cols());
    P_BA0.topRows(dim_) = P_BA0_.topRows(dim_);
    P_BA0_.swap(P_BA0);
  }
}

}  // namespace slamlab
