// The scaled unscented transform (Julier 2002): weights, the matrix square root with its
// fallback for singular covariances, sigma points that reproduce mean and covariance, exact
// propagation through a linear map, and the circular mean of headings near +-pi.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/angles.hpp"
#include "core/random.hpp"
#include "core/unscented.hpp"
#include "support/numeric_jacobian.hpp"
#include "support/random_matrices.hpp"

namespace slamlab {
namespace {

using testing::matrices_near;
using testing::random_matrix;

// A random SPD matrix with eigenvalues spread over a few decades.
Eigen::MatrixXd random_spd(int n, RandomStream* rng) {
  const Eigen::MatrixXd a = random_matrix(n, n, rng);
  return a * a.transpose() + 1e-2 * Eigen::MatrixXd::Identity(n, n);
}

// A random PSD matrix of the given rank (< n: singular, no Cholesky factor).
Eigen::MatrixXd random_psd(int n, int rank, RandomStream* rng) {
  const Eigen::MatrixXd a = random_matrix(n, rank, rng);
  return a * a.transpose();
}

// Weighted covariance of the columns about a given mean.
Eigen::MatrixXd weighted_cov(const Eigen::MatrixXd& points, const Eigen::VectorXd& mean,
                             const Eigen::VectorXd& weights) {
  const Eigen::MatrixXd d = points.colwise() - mean;
  return d * weights.asDiagonal() * d.transpose();
}

struct UtCase {
  std::string name;
  int dim;
  UnscentedParams params;
};

std::vector<UtCase> ut_cases() {
  std::vector<UtCase> cases;
  for (int n : {1, 2, 3, 5, 8}) {
    const std::string d = "dim" + std::to_string(n);
    cases.push_back({d + "_default", n, UnscentedParams{}});
    cases.push_back({d + "_alpha0p5", n, UnscentedParams{0.5, 2.0, 0.0}});
    cases.push_back({d + "_alpha1em2", n, UnscentedParams{1e-2, 2.0, 1.0}});
    // Julier's kappa = 3 - n: a negative central weight for n > 3.
    cases.push_back({d + "_kappa3minusn", n, UnscentedParams{1.0, 0.0, 3.0 - n}});
  }
  return cases;
}

class UnscentedCases : public ::testing::TestWithParam<UtCase> {};

TEST_P(UnscentedCases, WeightsFollowTheScaledTransform) {
  const UtCase& c = GetParam();
  const SigmaWeights w = sigma_weights(c.dim, c.params);
  const double n = c.dim;
  const double a = c.params.alpha;
  const double lambda = a * a * (n + c.params.kappa) - n;
  ASSERT_EQ(w.mean.size(), 2 * c.dim + 1);
  ASSERT_EQ(w.covariance.size(), 2 * c.dim + 1);
  EXPECT_NEAR(w.mean.sum(), 1.0, 1e-12 * std::max(1.0, std::abs(w.mean(0))));
  EXPECT_NEAR(w.mean(0), lambda / (n + lambda), 1e-12 * std::max(1.0, std::abs(w.mean(0))));
  // 1 - alpha^2 + beta, not the misprinted (docs/models.md, UKF) 1 - lambda^2 + beta.
  EXPECT_NEAR(w.covariance(0) - w.mean(0), 1.0 - a * a + c.params.beta, 1e-9);
  for (int i = 1; i < 2 * c.dim + 1; ++i) {
    EXPECT_DOUBLE_EQ(w.mean(i), 1.0 / (2.0 * (n + lambda)));
    EXPECT_DOUBLE_EQ(w.covariance(i), w.mean(i));
  }
  EXPECT_DOUBLE_EQ(w.scale, std::sqrt(n + lambda));
}

TEST_P(UnscentedCases, SigmaPointsReproduceMeanAndCovariance) {
  const UtCase& c = GetParam();
  RandomStream rng(100 + static_cast<std::uint64_t>(c.dim), 1);
  const SigmaWeights w = sigma_weights(c.dim, c.params);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd mean = random_matrix(c.dim, 1, &rng);
    const Eigen::MatrixXd cov = random_spd(c.dim, &rng);
    Eigen::MatrixXd points;
    ASSERT_TRUE(sigma_points(mean, cov, w, {}, &points));
    ASSERT_EQ(points.cols(), 2 * c.dim + 1);
    // Small alpha gives weights of order 1 / alpha^2: the sums cancel that much.
    const double tol = 1e-12 * std::max(1.0, w.mean.cwiseAbs().maxCoeff()) * cov.norm();
    EXPECT_TRUE(matrices_near(points * w.mean, mean, tol));
    EXPECT_TRUE(matrices_near(weighted_cov(points, mean, w.covariance), cov, tol));
  }
}

TEST_P(UnscentedCases, ExactForALinearMap) {
  // y = A x + b: the UT mean is A m + b and its covariance A P A^T, whatever the parameters.
  const UtCase& c = GetParam();
  RandomStream rng(200 + static_cast<std::uint64_t>(c.dim), 2);
  const SigmaWeights w = sigma_weights(c.dim, c.params);
  for (int out_dim : {1, c.dim, c.dim + 2}) {
    const Eigen::MatrixXd A = random_matrix(out_dim, c.dim, &rng);
    const Eigen::VectorXd b = random_matrix(out_dim, 1, &rng);
    const Eigen::VectorXd mean = random_matrix(c.dim, 1, &rng);
    const Eigen::MatrixXd cov = random_spd(c.dim, &rng);
    Eigen::MatrixXd points;
    ASSERT_TRUE(sigma_points(mean, cov, w, {}, &points));
    const Eigen::MatrixXd y = (A * points).colwise() + b;
    const Eigen::VectorXd y_mean = weighted_mean(y, w.mean, {});
    const Eigen::MatrixXd y_cov = deviations(y, y_mean, {}) * w.covariance.asDiagonal() *
                                  deviations(y, y_mean, {}).transpose();
    const Eigen::MatrixXd expected_cov = A * cov * A.transpose();
    const double tol = 1e-11 * std::max(1.0, w.mean.cwiseAbs().maxCoeff()) *
                       std::max(1.0, expected_cov.norm() + (A * mean + b).norm());
    EXPECT_TRUE(matrices_near(y_mean, A * mean + b, tol));
    EXPECT_TRUE(matrices_near(y_cov, expected_cov, tol));
  }
}

INSTANTIATE_TEST_SUITE_P(Params, UnscentedCases, ::testing::ValuesIn(ut_cases()),
                         [](const ::testing::TestParamInfo<UtCase>& info) {
                           return info.param.name;
                         });

// ---------------------------------------------------------------------------------------
// psd_sqrt

TEST(PsdSqrt, FactorsRandomSpdMatrices) {
  RandomStream rng(5, 5);
  for (int n = 1; n <= 9; ++n) {
    const Eigen::MatrixXd cov = random_spd(n, &rng);
    Eigen::MatrixXd s;
    ASSERT_TRUE(psd_sqrt(cov, &s)) << "n = " << n;
    EXPECT_TRUE(matrices_near(s * s.transpose(), cov, 1e-12 * cov.norm()));
  }
}

// Rank-deficient PSD matrices: Eigen 3.4's LDLT reports NumericalIssue for many of them (an
// exact zero pivot followed by a rounding-size one), so a fallback built on it fails here.
TEST(PsdSqrt, FactorsSingularPsdMatricesThroughTheFallback) {
  RandomStream rng(6, 6);
  for (int n = 2; n <= 7; ++n) {
    for (int rank = 0; rank < n; ++rank) {
      const Eigen::MatrixXd cov = random_psd(n, rank, &rng);
      Eigen::MatrixXd s;
      ASSERT_TRUE(psd_sqrt(cov, &s)) << "n = " << n << ", rank = " << rank;
      EXPECT_TRUE(matrices_near(s * s.transpose(), cov, 1e-10 * std::max(1.0, cov.norm())))
          << "n = " << n << ", rank = " << rank;
    }
  }
  // A state component known exactly: a zero row and column.
  Eigen::Matrix3d cov = Eigen::Vector3d(0.04, 0.0, 0.01).asDiagonal();
  Eigen::MatrixXd s;
  ASSERT_TRUE(psd_sqrt(cov, &s));
  EXPECT_TRUE(matrices_near(s * s.transpose(), cov, 1e-15));
}

TEST(PsdSqrt, SingularSigmaPointsStillReproduceTheCovariance) {
  RandomStream rng(7, 7);
  const SigmaWeights w = sigma_weights(5, UnscentedParams{});
  const Eigen::VectorXd mean = random_matrix(5, 1, &rng);
  const Eigen::MatrixXd cov = random_psd(5, 2, &rng);
  Eigen::MatrixXd points;
  ASSERT_TRUE(sigma_points(mean, cov, w, {}, &points));
  EXPECT_TRUE(matrices_near(points * w.mean, mean, 1e-12));
  EXPECT_TRUE(matrices_near(weighted_cov(points, mean, w.covariance), cov, 1e-10 * cov.norm()));
}

TEST(PsdSqrt, RefusesIndefiniteMatrices) {
  Eigen::MatrixXd s;
  EXPECT_FALSE(psd_sqrt(Eigen::Vector2d(1.0, -1.0).asDiagonal().toDenseMatrix(), &s));
  Eigen::Matrix2d not_psd;  // eigenvalues 3 and -1
  not_psd << 1, 2, 2, 1;
  const Status st = psd_sqrt(not_psd, &s);
  EXPECT_FALSE(st);
  EXPECT_FALSE(st.reason().empty());
  EXPECT_FALSE(psd_sqrt(-Eigen::Matrix3d::Identity(), &s));
}

TEST(PsdSqrt, RefusesNonFiniteMatrices) {
  Eigen::MatrixXd s;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
  cov(1, 0) = cov(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(psd_sqrt(cov, &s));
  cov = Eigen::Matrix2d::Identity();
  cov(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(psd_sqrt(cov, &s));
  Eigen::MatrixXd points;
  EXPECT_FALSE(sigma_points(Eigen::Vector2d::Zero(), cov, sigma_weights(2, {}), {}, &points));
}

// ---------------------------------------------------------------------------------------
// Angles in sigma points

TEST(UnscentedAngles, SigmaPointsOfAHeadingNearPiAreWrappedAndAverageToPi) {
  // Heading pi - 1e-3 with a 0.05 rad standard deviation: sigma points fall on both sides
  // of +-pi. An arithmetic mean of the wrapped values lands far from pi.
  const SigmaWeights w = sigma_weights(3, UnscentedParams{});
  const Eigen::Vector3d mean(1.0, 2.0, kPi - 1e-3);
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.01, 0.01, 0.05 * 0.05).asDiagonal();
  const std::vector<bool> angles{false, false, true};
  Eigen::MatrixXd points;
  ASSERT_TRUE(sigma_points(mean, cov, w, angles, &points));
  bool below = false, above = false;
  for (Eigen::Index c = 0; c < points.cols(); ++c) {
    EXPECT_GT(points(2, c), -kPi);
    EXPECT_LE(points(2, c), kPi);
    below = below || points(2, c) > 3.0;
    above = above || points(2, c) < -3.0;
  }
  ASSERT_TRUE(below && above) << "test set-up: the points must straddle +-pi";

  const Eigen::VectorXd m = weighted_mean(points, w.mean, angles);
  EXPECT_NEAR(angle_diff(m(2), mean(2)), 0.0, 1e-12);
  EXPECT_GT(std::abs(m(2)), 3.0);
  // The arithmetic mean of the same points is far off: what the circular mean guards against.
  EXPECT_GT(std::abs(angle_diff((points * w.mean)(2), mean(2))), 0.5);
  // The deviations wrap back to the true spread, so the covariance is reproduced.
  const Eigen::MatrixXd d = deviations(points, m, angles);
  EXPECT_TRUE(matrices_near(d * w.covariance.asDiagonal() * d.transpose(), cov, 1e-12));
}

TEST(UnscentedAngles, CircularMeanOfHeadingsOnBothSidesOfPi) {
  Eigen::MatrixXd points(1, 2);
  points << kPi - 0.1, -kPi + 0.1;
  const Eigen::Vector2d weights(0.5, 0.5);
  const double m = weighted_mean(points, weights, {true})(0);
  EXPECT_NEAR(std::abs(m), kPi, 1e-12);                                 // not 0
  EXPECT_NEAR(weighted_mean(points, weights, {false})(0), 0.0, 1e-15);  // what it guards against
  const Eigen::MatrixXd d = deviations(points, Eigen::VectorXd::Constant(1, kPi), {true});
  EXPECT_NEAR(d(0, 0), -0.1, 1e-12);
  EXPECT_NEAR(d(0, 1), 0.1, 1e-12);
}

}  // namespace
}  // namespace slamlab
