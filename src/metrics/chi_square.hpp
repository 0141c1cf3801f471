#pragma once

namespace slamlab {

// Regularized lower incomplete gamma P(a, x) (series for x < a + 1, Lentz continued
// fraction otherwise; Numerical Recipes 3rd ed., section 6.2).
double regularized_gamma_p(double a, double x);

// CDF and quantile of the chi-square distribution with dof degrees of freedom.
double chi_square_cdf(double x, double dof);
double chi_square_quantile(double probability, double dof);

// Two-sided interval that holds the average of `runs` independent chi-square(dof) values
// with the given probability: [q((1-p)/2, runs*dof), q((1+p)/2, runs*dof)] / runs
// (Bar-Shalom, Li, Kirubarajan, "Estimation with Applications to Tracking and
// Navigation", 2001, section 5.4.2).
struct ChiSquareBand {
  double lower = 0.0;
  double upper = 0.0;
  bool contains(double value) const { return value >= lower && value <= upper; }
};
ChiSquareBand chi_square_band(int dof, int runs = 1, double probability = 0.95);

// The same for the average of `count` independent chi-square values whose degrees of
// freedom sum to total_dof (their sum is chi-square with total_dof):
// [q((1-p)/2, total_dof), q((1+p)/2, total_dof)] / count.
ChiSquareBand chi_square_sum_band(long total_dof, long count, double probability = 0.95);

}  // namespace slamlab
