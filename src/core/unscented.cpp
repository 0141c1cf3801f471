#include "core/unscented.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "core/angles.hpp"

namespace slamlab {

SigmaWeights sigma_weights(int dim, const UnscentedParams& params) {
  const double n = dim;
  const double lambda = params.alpha * params.alpha * (n + params.kappa) - n;
  const int count = 2 * dim + 1;
  SigmaWeights w;
  w.mean = Eigen::VectorXd::Constant(count, 1.0 / (2.0 * (n + lambda)));
  w.covariance = w.mean;
  w.mean(0) = lambda / (n + lambda);
  // Julier's scaled UT: the extra 1 - alpha^2 + beta on the central covariance weight
  // (docs/models.md, UKF: the lab application misprints alpha as lambda).
  w.covariance(0) = w.mean(0) + 1.0 - params.alpha * params.alpha + params.beta;
  w.scale = std::sqrt(n + lambda);
  return w;
}

Status psd_sqrt(const Eigen::MatrixXd& cov, Eigen::MatrixXd* sqrt_cov) {
  if (!cov.allFinite()) return Status::failure("covariance has non-finite entries");
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() == Eigen::Success) {
    *sqrt_cov = llt.matrixL();
    return Status::ok();
  }
  // Singular but valid covariances (a state component known exactly) have no Cholesky
  // factor. LDL^T is no way out: Eigen's LDLT reports failure when an exact zero pivot is
  // followed by a rounding-size one, which rank-deficient matrices produce. The symmetric
  // eigendecomposition cov = V D V^T always exists; S = V sqrt(D) with D clipped at 0.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (cov + cov.transpose()));
  if (eigen.info() != Eigen::Success) return Status::failure("covariance factorization failed");
  const Eigen::VectorXd d = eigen.eigenvalues();
  const double tolerance = 1e-12 * std::max(1.0, d.cwiseAbs().maxCoeff());
  if (d.minCoeff() < -tolerance) {
    return Status::failure("covariance is not positive semi-definite (eigenvalue " +
                           std::to_string(d.minCoeff()) + ")");
  }
  *sqrt_cov = eigen.eigenvectors() * d.cwiseMax(0.0).cwiseSqrt().asDiagonal();
  return Status::ok();
}

Status sigma_points(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov,
                    const SigmaWeights& weights, const std::vector<bool>& is_angle,
                    Eigen::MatrixXd* points) {
  const int n = static_cast<int>(mean.size());
  Eigen::MatrixXd root;
  if (Status s = psd_sqrt(cov, &root); !s) return s;
  points->resize(n, 2 * n + 1);
  points->col(0) = mean;
  for (int i = 0; i < n; ++i) {
    points->col(1 + i) = mean + weights.scale * root.col(i);
    points->col(1 + n + i) = mean - weights.scale * root.col(i);
  }
  for (int r = 0; r < n; ++r) {
    if (r < static_cast<int>(is_angle.size()) && is_angle[r]) {
      for (int c = 0; c < points->cols(); ++c) (*points)(r, c) = wrap_angle((*points)(r, c));
    }
  }
  return Status::ok();
}

Eigen::VectorXd weighted_mean(const Eigen::MatrixXd& points, const Eigen::VectorXd& weights,
                              const std::vector<bool>& is_angle) {
  Eigen::VectorXd mean = points * weights;
  for (int r = 0; r < points.rows(); ++r) {
    if (r < static_cast<int>(is_angle.size()) && is_angle[r]) {
      const double s = (points.row(r).array().sin().matrix() * weights).value();
      const double c = (points.row(r).array().cos().matrix() * weights).value();
      mean(r) = wrap_angle(std::atan2(s, c));  // atan2 may return -pi
    }
  }
  return mean;
}

Eigen::MatrixXd deviations(const Eigen::MatrixXd& points, const Eigen::VectorXd& mean,
                           const std::vector<bool>& is_angle) {
  Eigen::MatrixXd d = points.colwise() - mean;
  for (int r = 0; r < d.rows(); ++r) {
    if (r < static_cast<int>(is_angle.size()) && is_angle[r]) {
      for (int c = 0; c < d.cols(); ++c) d(r, c) = wrap_angle(d(r, c));
    }
  }
  return d;
}

}  // namespace slamlab
