#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "core/status.hpp"

namespace slamlab {

// Parameters of the scaled unscented transform (Julier 2002, "The scaled unscented
// transformation"): lambda = alpha^2 (n + kappa) - n, W0m = lambda / (n + lambda),
// W0c = W0m + 1 - alpha^2 + beta, Wi = 1 / (2 (n + lambda)).
// Defaults alpha = 1, beta = 2, kappa = 0: no negative weights for any state size, beta = 2
// is optimal for Gaussian priors.
struct UnscentedParams {
  double alpha = 1.0;
  double beta = 2.0;
  double kappa = 0.0;

  // The first setting out of range: its key and what it must be. The one rule set: the
  // scenario (ukf.KEY) and the log (its unscented line) both report it. lambda + n =
  // alpha^2 (n + kappa) must be positive for every state the UKF carries; the smallest is the
  // pose, n = 3 (a map only adds dimensions).
  struct Invalid {
    const char* key;
    std::string expected;
  };
  std::optional<Invalid> first_invalid(int min_state_dim = 3) const {
    if (!(std::isfinite(alpha) && alpha > 0.0)) return Invalid{"alpha", "a number > 0"};
    if (!(std::isfinite(beta) && beta >= 0.0)) return Invalid{"beta", "a number >= 0"};
    if (!(std::isfinite(kappa) && min_state_dim + kappa > 0.0)) {
      const std::string n = std::to_string(min_state_dim);
      return Invalid{"kappa", "a number > -" + n + " (so that alpha^2 (" + n + " + kappa) > 0)"};
    }
    return std::nullopt;
  }
  bool is_valid(std::string* why, int min_state_dim = 3) const {
    const std::optional<Invalid> invalid = first_invalid(min_state_dim);
    if (invalid && why)
      *why = std::string("unscented ") + invalid->key + ": expected " + invalid->expected;
    return !invalid;
  }
};

struct SigmaWeights {
  Eigen::VectorXd mean;        // W^(m), 2n + 1 entries
  Eigen::VectorXd covariance;  // W^(c)
  double scale = 0.0;          // sqrt(n + lambda): the spread of the points in sigmas
};

SigmaWeights sigma_weights(int dim, const UnscentedParams& params);

// A square root S with S S^T = cov for a symmetric positive semi-definite cov (Cholesky,
// falling back to the symmetric eigendecomposition for singular matrices). Fails for an indefinite
// or non-finite cov.
Status psd_sqrt(const Eigen::MatrixXd& cov, Eigen::MatrixXd* sqrt_cov);

// Columns: mean, mean + scale * S_i, mean - scale * S_i (i = 1..n). Angles in is_angle
// are wrapped.
Status sigma_points(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov,
                    const SigmaWeights& weights, const std::vector<bool>& is_angle,
                    Eigen::MatrixXd* points);

// Weighted mean of the columns; entries flagged in is_angle get the circular mean
// atan2(sum w sin, sum w cos), so headings near +-pi average correctly.
Eigen::VectorXd weighted_mean(const Eigen::MatrixXd& points, const Eigen::VectorXd& weights,
                              const std::vector<bool>& is_angle);

// Column-wise point - mean, with angle entries wrapped.
Eigen::MatrixXd deviations(const Eigen::MatrixXd& points, const Eigen::VectorXd& mean,
                           const std::vector<bool>& is_angle);

}  // namespace slamlab
