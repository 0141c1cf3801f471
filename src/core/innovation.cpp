#include <Eigen/Cholesky>

#include "core/estimator.hpp"

namespace slamlab {

std::optional<double> Innovation::nis() const {
  if (nu.size() == 0 || S.rows() != nu.size() || S.cols() != nu.size()) return std::nullopt;
  // The symmetric part, as GaussianState::update factors it.
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (S + S.transpose()));
  if (llt.info() != Eigen::Success) return std::nullopt;
  return llt.matrixL().solve(nu).squaredNorm();
}

}  // namespace slamlab
