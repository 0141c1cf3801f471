// Metrics: chi-square quantiles against published values, the N-run band, pose NEES by hand
// (with the heading error wrapped), per-run scores, the Monte-Carlo summary and the rigid
// map alignment.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/angles.hpp"
#include "metrics/alignment.hpp"
#include "metrics/chi_square.hpp"
#include "metrics/metrics.hpp"
#include "metrics/montecarlo.hpp"
#include "record/run_record.hpp"

namespace slamlab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(ChiSquare, QuantilesMatchPublishedValues) {
  // MATLAB chi2inv / R qchisq, 7 significant digits.
  EXPECT_NEAR(chi_square_quantile(0.975, 3), 9.348404, 1e-6);
  EXPECT_NEAR(chi_square_quantile(0.025, 3), 0.2157953, 1e-7);
  EXPECT_NEAR(chi_square_quantile(0.95, 2), 5.991465, 1e-6);
  EXPECT_NEAR(chi_square_quantile(0.5, 1), 0.4549364, 1e-7);
  EXPECT_NEAR(chi_square_quantile(0.99, 10), 23.20925, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.025, 150), 117.9846, 1e-4);
  EXPECT_NEAR(chi_square_quantile(0.975, 150), 185.8004, 1e-4);
}

TEST(ChiSquare, CdfHasTheClosedFormForTwoDof) {
  for (double x : {0.1, 1.0, 2.0, 5.0, 20.0}) {
    EXPECT_NEAR(chi_square_cdf(x, 2), 1.0 - std::exp(-x / 2), 1e-14) << x;
    EXPECT_NEAR(regularized_gamma_p(1.0, x), 1.0 - std::exp(-x), 1e-14) << x;
  }
  EXPECT_EQ(chi_square_cdf(0.0, 3), 0.0);
  EXPECT_NEAR(chi_square_cdf(chi_square_quantile(0.3, 7), 7), 0.3, 1e-12);
}

TEST(ChiSquare, QuantileRefusesProbabilitiesOutsideZeroOne) {
  EXPECT_THROW(chi_square_quantile(0.0, 3), std::domain_error);
  EXPECT_THROW(chi_square_quantile(1.0, 3), std::domain_error);
  EXPECT_THROW(chi_square_quantile(0.5, 0), std::domain_error);
}

TEST(ChiSquare, BandOfFiftyRunsOfAThreeDofNees) {
  // [chi2inv(0.025, 150), chi2inv(0.975, 150)] / 50.
  const ChiSquareBand band = chi_square_band(3, 50);
  EXPECT_NEAR(band.lower, 117.9846 / 50, 1e-5);
  EXPECT_NEAR(band.upper, 185.8004 / 50, 1e-5);
  EXPECT_TRUE(band.contains(3.0));
  EXPECT_FALSE(band.contains(2.3));
  EXPECT_FALSE(band.contains(3.8));
  const ChiSquareBand one = chi_square_band(3);
  EXPECT_NEAR(one.lower, 0.2157953, 1e-7);
  EXPECT_NEAR(one.upper, 9.348404, 1e-6);
}

TEST(PoseNees, ByHandWithTheHeadingErrorWrapped) {
  // Truth just below pi, estimate just above -pi: the heading error is -0.1, not 2 pi - 0.1.
  const Pose2 truth(1.0, 2.0, kPi - 0.05);
  const Pose2 mean(1.1, 1.9, -kPi + 0.05);
  const Eigen::Matrix3d diag = Eigen::Vector3d(0.01, 0.04, 0.01).asDiagonal();
  const std::optional<double> nees = pose_nees(truth, mean, diag);
  ASSERT_TRUE(nees.has_value());
  EXPECT_NEAR(*nees, 0.01 / 0.01 + 0.01 / 0.04 + 0.01 / 0.01, 1e-12);  // 2.25

  // With correlations: e^T P^-1 e for e = (-0.1, 0.1, -0.1), P^-1 written out for
  // P = [[2, 1, 0], [1, 2, 0], [0, 0, 4]] * 0.01: the xy block inverts to [[2, -1], [-1, 2]] / 3.
  Eigen::Matrix3d P;
  P << 2, 1, 0, 1, 2, 0, 0, 0, 4;
  P *= 0.01;
  const double a = -0.1, b = 0.1;
  const double xy = (2 * a * a - 2 * a * b + 2 * b * b) / 3 / 0.01;  // = 2
  const double th = 0.01 / 0.04;
  EXPECT_NEAR(*pose_nees(truth, mean, P), xy + th, 1e-12);
}

TEST(PoseNees, UndefinedForASingularCovariance) {
  EXPECT_FALSE(pose_nees(Pose2::Zero(), Pose2::Zero(), Eigen::Matrix3d::Zero()).has_value());
  EXPECT_FALSE(pose_nees(Pose2::Zero(), Pose2(0.1, 0, 0),
                         Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal().toDenseMatrix())
                   .has_value());
}

TEST(PoseNees, UndefinedPastTheConditionLimitWhateverTheUnits) {
  // x and y correlated to 1 - 1e-12: the correlation matrix has eigenvalues 2 and 1e-12 (and
  // 1 for theta), condition number 2e12, past the limit; at 1 - 1e-6 it is 2e6, inside.
  auto correlated = [](double rho, double std_x_m, double std_y_m) {
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
    P(0, 0) = std_x_m * std_x_m;
    P(1, 1) = std_y_m * std_y_m;
    P(0, 1) = P(1, 0) = rho * std_x_m * std_y_m;
    P(2, 2) = 0.01;
    return P;
  };
  const Pose2 truth(0.01, -0.01, 0.0);
  EXPECT_FALSE(pose_nees(truth, Pose2::Zero(), correlated(1.0 - 1e-12, 1.0, 1.0)).has_value());
  EXPECT_TRUE(pose_nees(truth, Pose2::Zero(), correlated(1.0 - 1e-6, 1.0, 1.0)).has_value());
  // The same shapes in other units of x and y (a covariance of millimetres and kilometres):
  // the same decisions, which a limit on the condition number of P itself would not give.
  EXPECT_FALSE(pose_nees(truth, Pose2::Zero(), correlated(1.0 - 1e-12, 1e-3, 1e3)).has_value());
  EXPECT_TRUE(pose_nees(truth, Pose2::Zero(), correlated(1.0 - 1e-6, 1e-3, 1e3)).has_value());
  EXPECT_NEAR(correlation_condition_number(correlated(0.5, 1e-3, 1e3)), 1.5 / 0.5, 1e-9);
  // Small is not singular: a covariance of a micrometre in every direction has a NEES.
  const Eigen::Matrix3d tiny = Eigen::Matrix3d::Identity() * 1e-12;
  ASSERT_TRUE(pose_nees(Pose2(1e-6, 0, 0), Pose2::Zero(), tiny).has_value());
  EXPECT_NEAR(*pose_nees(Pose2(1e-6, 0, 0), Pose2::Zero(), tiny), 1.0, 1e-9);
  EXPECT_EQ(correlation_condition_number(Eigen::Matrix3d::Zero()),
            std::numeric_limits<double>::infinity());
}

TEST(ChiSquare, SumBandForManyDegreesOfFreedomMatchesWilsonHilferty) {
  // For k = 3e5 the Wilson-Hilferty cube q = k (1 - 2/(9k) + z sqrt(2/(9k)))^3 is accurate
  // to far better than 1e-6 relative (its error falls like 1/k).
  const long k = 300000;
  const double z = 1.959963984540054;  // standard normal 0.975 quantile
  const double c = 2.0 / (9.0 * k);
  const double upper = k * std::pow(1.0 - c + z * std::sqrt(c), 3);
  const double lower = k * std::pow(1.0 - c - z * std::sqrt(c), 3);
  const ChiSquareBand band = chi_square_sum_band(k, 100000);
  EXPECT_NEAR(band.upper, upper / 100000, 1e-6 * upper / 100000);
  EXPECT_NEAR(band.lower, lower / 100000, 1e-6 * lower / 100000);
  EXPECT_DOUBLE_EQ(chi_square_band(3, 50).upper, chi_square_sum_band(150, 50).upper);
}

TEST(Nis, SummaryByHand) {
  NisSummary s = summarize_nis({3.0, kNaN, 100.0, 1.0, 0.0}, {2, 0, 2, 4, 0});
  // Two-sided 95% bands: chi2(2) [0.0506, 7.378] holds 3 but not 100; chi2(4) [0.484, 11.14]
  // holds 1. The steps with dof 0 corrected nothing.
  EXPECT_EQ(s.steps, 3);
  EXPECT_EQ(s.dof_sum, 8);
  EXPECT_EQ(s.inside, 2);
  EXPECT_NEAR(*s.anis(), 104.0 / 3, 1e-12);
  EXPECT_NEAR(*s.anis_expected(), 8.0 / 3, 1e-15);
  EXPECT_NEAR(*s.in_95_band(), 2.0 / 3, 1e-15);
  EXPECT_DOUBLE_EQ(s.anis_band()->lower, chi_square_sum_band(8, 3).lower);
  s.add(summarize_nis({2.0}, {2}));
  EXPECT_EQ(s.steps, 4);
  EXPECT_NEAR(*s.anis(), 106.0 / 4, 1e-12);
  EXPECT_FALSE(NisSummary{}.anis().has_value());
  EXPECT_FALSE(NisSummary{}.anis_band().has_value());
}

RunRecord two_step_record() {
  RunRecord r;
  r.has_truth = true;
  r.t_s = {0.0, 0.1};
  r.true_pose = {Pose2(0, 0, kPi - 0.01), Pose2(1, 0, kPi - 0.01)};
  r.command = {Control{}, Control{}};
  r.scan = {Scan{Sighting{1, 1.0, 0.0, 0}},
            Scan{Sighting{1, 1.0, 0.0, 0}, Sighting{2, 1.0, 0.0, 0}}};
  r.true_landmarks = {Landmark{1, 1.0, 1.0, 0}, Landmark{2, 3.0, 0.0, 0}, Landmark{3, 9, 9, 0}};
  return r;
}

TEST(ComputeMetrics, ScoresATrackByHand) {
  const RunRecord r = two_step_record();
  FilterTrack t;
  t.name = "ekf";
  t.mean = {Pose2(0.3, 0.4, -kPi + 0.01), Pose2(1.0, 0.0, kPi - 0.01)};
  t.pose_cov = {Eigen::Matrix3d::Identity() * 0.25, Eigen::Matrix3d::Zero()};
  LandmarkEstimate l1{1, Eigen::Vector2d(1.0, 1.1), Eigen::Matrix2d::Identity() * 4e-4, 2};
  LandmarkEstimate l2{2, Eigen::Vector2d(3.3, 0.4), Eigen::Matrix2d::Identity() * 1e-2, 1};
  t.snapshots = {LandmarkSnapshot{1, {l1, l2}, {}}};
  const FilterMetrics m = compute_metrics(r, t);
  EXPECT_NEAR(m.position_rmse_m, std::sqrt(0.25 / 2), 1e-15);          // errors 0.5 and 0
  EXPECT_NEAR(m.heading_rmse_rad, std::sqrt(0.02 * 0.02 / 2), 1e-14);  // wrapped: 0.02, 0
  EXPECT_NEAR(m.final_position_error_m, 0.0, 1e-15);
  ASSERT_TRUE(m.anees.has_value());  // step 1 has no NEES (zero covariance)
  EXPECT_NEAR(*m.anees, (0.09 + 0.16 + 0.0004) / 0.25, 1e-12);
  EXPECT_TRUE(std::isnan(m.nees[1]));
  EXPECT_EQ(m.nees_undefined_steps, 1);
  ASSERT_TRUE(m.anees_band.has_value());  // one defined step: the one-step band
  EXPECT_DOUBLE_EQ(m.anees_band->upper, chi_square_band(3).upper);
  EXPECT_EQ(m.nis.steps, 0);  // the track has no innovations
  EXPECT_EQ(m.landmarks_mapped, 2);
  ASSERT_TRUE(m.landmark_rmse_m.has_value());
  EXPECT_NEAR(*m.landmark_rmse_m, std::sqrt((0.01 + 0.25) / 2), 1e-12);
  ASSERT_EQ(m.landmarks.size(), 3u);
  EXPECT_EQ(m.landmarks[0].observations, 2);
  EXPECT_EQ(m.landmarks[1].first_seen_step, 1);
  EXPECT_NEAR(m.landmarks[0].std_x_m, 0.02, 1e-15);
  EXPECT_FALSE(m.landmarks[2].mapped);
  EXPECT_EQ(m.landmarks[2].first_seen_step, -1);
}

FilterMetrics fake_metrics(const std::string& name, std::vector<double> nees,
                           TrackStatus status = TrackStatus::kOk) {
  FilterMetrics m;
  m.name = name;
  m.status = status;
  m.nees = std::move(nees);
  for (double v : m.nees) m.nees_undefined_steps += std::isnan(v) ? 1 : 0;
  m.nis = summarize_nis({static_cast<double>(m.nees.size())}, {2});
  m.position_rmse_m = 0.1;
  return m;
}

TEST(MonteCarlo, AveragesOverRunsAndStepsAndSkipsDivergedRuns) {
  const std::vector<std::vector<FilterMetrics>> runs{
      {fake_metrics("ekf", {kNaN, 2.0, 4.0}), fake_metrics("ukf", {1.0, 1.0})},
      {fake_metrics("ekf", {kNaN, 4.0, 2.0}), fake_metrics("ukf", {100.0}, TrackStatus::kDiverged)},
      {fake_metrics("ekf", {kNaN, 3.0}), fake_metrics("ukf", {5.0, 3.0})}};
  const std::vector<MonteCarloFilterSummary> s = summarize_monte_carlo(runs);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].name, "ekf");
  EXPECT_EQ(s[0].runs, 3);
  EXPECT_EQ(s[0].diverged, 0);
  EXPECT_NEAR(*s[0].anees, 15.0 / 5, 1e-15);
  EXPECT_TRUE(std::isnan(s[0].nees_by_step[0]));
  EXPECT_NEAR(s[0].nees_by_step[1], 3.0, 1e-15);
  EXPECT_EQ(s[0].runs_by_step, (std::vector<int>{0, 3, 2}));
  // Judged: step 1 only (all three runs); 3.0 is inside the 3-run band.
  ASSERT_TRUE(s[0].steps_in_band.has_value());
  EXPECT_EQ(*s[0].steps_in_band, 1.0);
  EXPECT_EQ(s[0].nees_undefined_steps, 3);
  EXPECT_EQ(s[0].nis.steps, 3);                                 // one update step per run
  EXPECT_NEAR(*s[0].nis.anis(), (3.0 + 3.0 + 2.0) / 3, 1e-15);  // NIS = steps, see fake_metrics

  EXPECT_EQ(s[1].diverged, 1);
  EXPECT_NEAR(*s[1].anees, 10.0 / 4, 1e-15);  // the diverged run's 100 is left out
  EXPECT_DOUBLE_EQ(s[1].band.upper, chi_square_band(3, 2).upper);
  EXPECT_NEAR(s[1].position_rmse_m.mean, 0.1, 1e-15);
}

TEST(Alignment, RecoversARigidMotionExactly) {
  const std::vector<Eigen::Vector2d> from{{0, 0}, {1, 0}, {0, 2}, {3, 1}};
  const RigidTransform2 truth{0.7, Eigen::Vector2d(1.5, -2.0)};
  std::vector<Eigen::Vector2d> to;
  for (const auto& p : from) to.push_back(truth.apply(p));
  const auto t = align_rigid_2d(from, to);
  ASSERT_TRUE(t);
  EXPECT_NEAR(t->rotation_rad, 0.7, 1e-12);
  EXPECT_NEAR((t->translation_m - truth.translation_m).norm(), 0.0, 1e-12);
  EXPECT_FALSE(align_rigid_2d({{0, 0}}, {{1, 1}}));
}

}  // namespace
}  // namespace slamlab
