#pragma once

// The one numeric-Jacobian helper every Jacobian test uses (design.md, habit 4).

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/angles.hpp"

namespace slamlab::testing {

// Central difference d f / d x at x: column i is (f(x + h_i e_i) - f(x - h_i e_i)) / (2 h_i)
// with h_i = step * max(1, |x_i|). Outputs flagged in output_is_angle have their difference
// wrapped first, so a bearing or heading that crosses +-pi between the two evaluations
// still gives the small true difference instead of one near 2 pi.
// Error: O(h^2) truncation plus O(eps / h) rounding; h = 1e-5 balances them near 1e-10.
template <typename Function>
Eigen::MatrixXd numeric_jacobian(Function&& f, const Eigen::VectorXd& x,
                                 const std::vector<bool>& output_is_angle = {},
                                 double step = 1e-5) {
  const Eigen::VectorXd y0 = f(x);
  Eigen::MatrixXd J(y0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = step * std::max(1.0, std::abs(x(i)));
    Eigen::VectorXd plus = x, minus = x;
    plus(i) += h;
    minus(i) -= h;
    Eigen::VectorXd diff = f(plus) - f(minus);
    for (Eigen::Index r = 0; r < diff.size(); ++r) {
      if (r < static_cast<Eigen::Index>(output_is_angle.size()) &&
          output_is_angle[static_cast<std::size_t>(r)]) {
        diff(r) = wrap_angle(diff(r));
      }
    }
    J.col(i) = diff / (plus(i) - minus(i));  // the step actually taken, after rounding
  }
  return J;
}

// Entry-wise |analytic - numeric| <= rel_tol * max(1, |numeric|): relative for large
// entries, absolute near zero (where a relative test would be meaningless).
inline ::testing::AssertionResult jacobians_match(const Eigen::MatrixXd& analytic,
                                                  const Eigen::MatrixXd& numeric,
                                                  double rel_tol = 1e-6) {
  if (analytic.rows() != numeric.rows() || analytic.cols() != numeric.cols()) {
    return ::testing::AssertionFailure() << "shape " << analytic.rows() << "x" << analytic.cols()
                                         << " vs " << numeric.rows() << "x" << numeric.cols();
  }
  for (Eigen::Index r = 0; r < analytic.rows(); ++r) {
    for (Eigen::Index c = 0; c < analytic.cols(); ++c) {
      const double bound = rel_tol * std::max(1.0, std::abs(numeric(r, c)));
      if (!(std::abs(analytic(r, c) - numeric(r, c)) <= bound)) {
        return ::testing::AssertionFailure()
               << "entry (" << r << "," << c << "): analytic " << analytic(r, c) << ", numeric "
               << numeric(r, c) << "\nanalytic:\n"
               << analytic << "\nnumeric:\n"
               << numeric;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// The same entry-wise comparison for any two matrices (means, covariances).
inline ::testing::AssertionResult matrices_near(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                                double abs_tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << "shape " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  }
  const double worst = (a - b).cwiseAbs().maxCoeff();
  if (!(worst <= abs_tol)) {
    return ::testing::AssertionFailure()
           << "max |a - b| = " << worst << " > " << abs_tol << "\na:\n"
           << a << "\nb:\n"
           << b;
  }
  return ::testing::AssertionSuccess();
}

}  // namespace slamlab::testing
