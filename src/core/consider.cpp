#include "core/consider.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "core/range_bearing.hpp"

namespace slamlab {

ConsiderBlock::ConsiderBlock(const ConsiderParams& params, const std::vector<Landmark>& known_map)
    : params_(params) {
  for (const Landmark& l : known_map) {
    if (index_.count(l.id)) continue;
    index_[l.id] = static_cast<int>(position_m_.size());
    position_m_.emplace_back(l.x_m, l.y_m);
  }
  const auto n = static_cast<Eigen::Index>(4 * position_m_.size());
  P_xc_ = Eigen::MatrixXd::Zero(3, n);
  P_cc_.resize(n);
  const double p2 = params.landmark_position_std_m * params.landmark_position_std_m;
  const double r2 = params.range_bias_std_m * params.range_bias_std_m;
  const double b2 = params.bearing_bias_std_rad * params.bearing_bias_std_rad;
  for (Eigen::Index j = 0; j < n / 4; ++j) P_cc_.segment<4>(4 * j) << p2, p2, r2, b2;
}

int ConsiderBlock::index_of(int landmark_id) const {
  auto it = index_.find(landmark_id);
  return it == index_.end() ? -1 : it->second;
}

void ConsiderBlock::predict(const Eigen::Matrix3d& G, double dt_s) {
  P_xc_ = G * P_xc_;
  if (params_.bias_correlation_time_s > 0.0) {
    const double a = std::exp(-dt_s / params_.bias_correlation_time_s);
    for (Eigen::Index j = 0; j < P_xc_.cols() / 4; ++j) P_xc_.middleCols<2>(4 * j + 2) *= a;
  }
  pending_ = false;
}

Eigen::Matrix<double, 2, 4> ConsiderBlock::jacobian(const Pose2& pose,
                                                    const Eigen::Vector2d& landmark_m) {
  Eigen::Matrix<double, 2, 3> J_pose;
  Eigen::Matrix2d J_landmark;
  observe_landmark(pose, landmark_m, &J_pose, &J_landmark);
  Eigen::Matrix<double, 2, 4> J;
  J << J_landmark, Eigen::Matrix2d::Identity();
  return J;
}

bool ConsiderBlock::augment(const Pose2& pose, const Eigen::Matrix3d& P_xx,
                            const std::vector<int>& landmark_ids, Eigen::MatrixXd* H,
                            Eigen::MatrixXd* S) {
  pending_ = false;
  const auto m = static_cast<Eigen::Index>(2 * landmark_ids.size());
  const Eigen::MatrixXd H_pose = *H;  // m x 3
  // Per sighting: its landmark's column and H_c's 2 x 4 block there.
  std::vector<Eigen::Index> col(landmark_ids.size(), -1);
  std::vector<Eigen::Matrix<double, 2, 4>> Hc(landmark_ids.size());
  C_zc_ = Eigen::MatrixXd::Zero(m, P_xc_.cols());
  Eigen::MatrixXd Pxc_HcT = Eigen::MatrixXd::Zero(3, m);
  for (std::size_t i = 0; i < landmark_ids.size(); ++i) {
    const int j = index_of(landmark_ids[i]);
    if (j < 0) continue;  // not on the known map: no consider terms
    col[i] = 4 * j;
    Hc[i] = jacobian(pose, position_m_[static_cast<std::size_t>(j)]);
    const auto r = static_cast<Eigen::Index>(2 * i);
    Pxc_HcT.middleCols<2>(r) = P_xc_.middleCols<4>(col[i]) * Hc[i].transpose();
    C_zc_.block<2, 4>(r, col[i]) = Hc[i] * P_cc_.segment<4>(col[i]).asDiagonal();
  }
  // Cov(z, c) = H_x P_xc + H_c P_cc; Cov(x, z) = P_xx H_x^T + P_xc H_c^T.
  C_zc_.noalias() += H_pose * P_xc_;
  C_xz_ = P_xx * H_pose.transpose() + Pxc_HcT;
  const Eigen::MatrixXd cross = H_pose * Pxc_HcT;
  S_ = *S + cross + cross.transpose();
  for (std::size_t i = 0; i < landmark_ids.size(); ++i) {
    if (col[i] < 0) continue;
    for (std::size_t k = 0; k < landmark_ids.size(); ++k) {
      if (col[k] != col[i]) continue;
      S_.block<2, 2>(static_cast<Eigen::Index>(2 * i), static_cast<Eigen::Index>(2 * k)) +=
          Hc[i] * P_cc_.segment<4>(col[i]).asDiagonal() * Hc[k].transpose();
    }
  }
  const Eigen::LLT<Eigen::Matrix3d> llt(P_xx);
  if (llt.info() != Eigen::Success) return false;
  *H = llt.solve(C_xz_).transpose();
  *S = S_;
  pending_ = true;
  return true;
}

void ConsiderBlock::commit(const std::vector<Eigen::Index>& kept) {
  if (!pending_ || kept.empty()) return;
  pending_ = false;
  const auto m = static_cast<Eigen::Index>(2 * kept.size());
  Eigen::MatrixXd C(3, m), Zc(m, P_xc_.cols()), S(m, m);
  for (std::size_t a = 0; a < kept.size(); ++a) {
    const auto ra = static_cast<Eigen::Index>(2 * a);
    C.middleCols<2>(ra) = C_xz_.middleCols<2>(2 * kept[a]);
    Zc.middleRows<2>(ra) = C_zc_.middleRows<2>(2 * kept[a]);
    for (std::size_t b = 0; b < kept.size(); ++b)
      S.block<2, 2>(ra, static_cast<Eigen::Index>(2 * b)) =
          S_.block<2, 2>(2 * kept[a], 2 * kept[b]);
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (S + S.transpose()));
  if (llt.info() != Eigen::Success) return;  // the state update refused it too
  P_xc_.noalias() -= C * llt.solve(Zc);
}

}  // namespace slamlab
