// Statistical consistency (Bar-Shalom, Li, Kirubarajan 2001, section 5.4.2) of EKF and UKF on
// the seed scenarios over Monte Carlo runs, tested so that a filter whose covariance is 25 %
// off fails (ConsistencyTestsHavePower):
// - per step, the N-run average NEES lies in the 95 % band of chi2(3N)/N with probability
//   0.95 for a consistent filter, so the count of the K steps inside is at least the 0.1 %
//   quantile of Binomial(K, 0.95);
// - the ANEES over runs and steps: the runs are independent, the steps of a run are not, so
//   the mean of the N per-run ANEES is tested against 3 with the spread of those N values
//   (its standard error), not with a chi-square band that would assume independent steps;
// - the NIS of every update step of the N runs: ANIS inside its chi2(sum of dof) band and the
//   count of steps inside their own 95 % band above the binomial bound; the innovations of a
//   consistent filter are white, so both are right.
// Several disjoint sets of N seeds are judged; a consistent filter fails a check of a set
// with probability about 0.1 %, and the test allows the failures a binomial count of those
// sets expects. The per-step NEES check assumes independent steps, which successive NEES are
// not (least of all in SLAM, where an error of the map stays): over 4 sets of 50 SLAM runs
// the consistent filters' share of steps in band ranged from 0.76 to 0.99, so there its
// allowance of one failing set is used, and the NIS carries the power.
// Also the NEES rule on a run whose covariance starts singular, and the seed SLAM map.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "core/angles.hpp"
#include "metrics/chi_square.hpp"
#include "metrics/metrics.hpp"
#include "metrics/montecarlo.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"
#include "support/sanitizers.hpp"

namespace slamlab {
namespace {

constexpr int kRunsPerSet = 50;

Scenario load(const std::string& file) {
  return load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/" + file);
}

// log of the binomial probability mass, by lgamma (no overflow for large n).
double log_binomial_pmf(long n, long k, double p) {
  return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + k * std::log(p) +
         (n - k) * std::log1p(-p);
}

// The largest c with P(X < c) <= alpha for X ~ Binomial(n, p): a count below c happens
// with probability at most alpha.
long binomial_lower_bound(long n, double p, double alpha) {
  double below = 0.0;  // P(X < c)
  long c = 0;
  while (c <= n) {
    const double next = below + std::exp(log_binomial_pmf(n, c, p));
    if (next > alpha) break;
    below = next;
    ++c;
  }
  return c;
}

// P(X > f) for X ~ Binomial(n, p).
double binomial_upper_tail(long n, long f, double p) {
  double tail = 0.0;
  for (long k = f + 1; k <= n; ++k) tail += std::exp(log_binomial_pmf(n, k, p));
  return tail;
}

TEST(Binomial, BoundsByHand) {
  // Binomial(2, 0.5): P(0) = 0.25, P(1) = 0.5, P(2) = 0.25.
  EXPECT_EQ(binomial_lower_bound(2, 0.5, 0.2), 0);
  EXPECT_EQ(binomial_lower_bound(2, 0.5, 0.25), 1);
  EXPECT_EQ(binomial_lower_bound(2, 0.5, 0.8), 2);
  EXPECT_NEAR(binomial_upper_tail(2, 0, 0.5), 0.75, 1e-12);
  EXPECT_NEAR(binomial_upper_tail(2, 1, 0.5), 0.25, 1e-12);
  // Near the normal approximation for large n: mean 1140, sd 7.55, 0.1 % at -3.09 sd.
  EXPECT_NEAR(binomial_lower_bound(1200, 0.95, 1e-3), 1140 - 3.09 * 7.55, 3.0);
}

// The same estimates with the covariances reported (pose and innovation) scaled: an
// overconfident (scale < 1) or underconfident (scale > 1) filter.
FilterTrack with_scaled_covariance(FilterTrack t, double scale) {
  for (Eigen::Matrix3d& P : t.pose_cov) P *= scale;
  for (double& nis : t.nis) nis /= scale;
  return t;
}

// Per seed set, per filter: the N runs' metrics of the filter as it is and with its
// covariance scaled by each of `scales`.
using SetMetrics = std::vector<std::vector<std::vector<FilterMetrics>>>;  // [scale][run][filter]

SetMetrics monte_carlo(const Scenario& scenario, std::uint64_t first_seed, int runs,
                       const std::vector<double>& scales) {
  SetMetrics all(scales.size());
  FilterRunOptions options;
  options.problem = scenario.problem;
  options.filters = {"ekf", "ukf"};
  options.unscented = scenario.unscented;
  options.snapshot_every = 1 << 30;  // only the final map is needed
  for (int i = 0; i < runs; ++i) {
    SimulationOptions sim = scenario.sim;
    sim.seed = first_seed + static_cast<std::uint64_t>(i);
    const RunRecord record = run_filters(sim, simulate(sim), options);
    for (std::size_t s = 0; s < scales.size(); ++s) {
      std::vector<FilterMetrics> metrics;
      for (const FilterTrack& t : record.filters) {
        FilterMetrics m = compute_metrics(record, with_scaled_covariance(t, scales[s]));
        m.landmarks.clear();
        metrics.push_back(std::move(m));
      }
      all[s].push_back(std::move(metrics));
    }
  }
  return all;
}

// The chance that a consistent filter fails each check of one set: 0.1 % (the binomial
// bound's tail; 3.29 sigma two-sided for the normal mean of the per-run ANEES; the NIS band
// at 99.9 %).
constexpr double kAlpha = 1e-3;
constexpr double kAneesSigmas = 3.29;

struct Verdict {
  bool steps_pass = false;
  bool anees_pass = false;
  double steps_in_band = 0.0;
  long steps_judged = 0, steps_bound = 0;
  double anees = 0.0, anees_se = 0.0;
  bool anis_pass = false;
  double anis = 0.0;
  ChiSquareBand anis_band;
  double nis_in_band = 0.0;
  long nis_bound = 0;
};

Verdict judge(const MonteCarloFilterSummary& s, const std::vector<std::vector<FilterMetrics>>& runs,
              std::size_t filter) {
  Verdict v;
  long judged = 0, inside = 0;
  for (std::size_t k = 0; k < s.nees_by_step.size(); ++k) {
    if (s.runs_by_step[k] != s.runs - s.diverged) continue;
    ++judged;
    if (s.band.contains(s.nees_by_step[k])) ++inside;
  }
  v.steps_judged = judged;
  v.steps_bound = binomial_lower_bound(judged, 0.95, kAlpha);
  v.steps_in_band = judged ? static_cast<double>(inside) / judged : 0.0;
  v.steps_pass = judged > 0 && inside >= v.steps_bound;
  // Per-run ANEES: independent across runs; their mean and standard error.
  std::vector<double> a;
  for (const auto& run : runs) {
    if (run[filter].anees) a.push_back(*run[filter].anees);
  }
  double mean = 0.0, sq = 0.0;
  for (double x : a) mean += x;
  mean /= static_cast<double>(a.size());
  for (double x : a) sq += (x - mean) * (x - mean);
  v.anees = mean;
  v.anees_se = std::sqrt(sq / static_cast<double>(a.size() - 1) / static_cast<double>(a.size()));
  v.anees_pass = std::fabs(mean - 3.0) <= kAneesSigmas * v.anees_se;
  if (s.nis.steps > 0) {
    v.anis = *s.nis.anis();
    v.anis_band = chi_square_sum_band(s.nis.dof_sum, s.nis.steps, 1.0 - kAlpha);
    v.nis_in_band = *s.nis.in_95_band();
    v.nis_bound = binomial_lower_bound(s.nis.steps, 0.95, kAlpha);
    v.anis_pass = v.anis_band.contains(v.anis) && s.nis.inside >= v.nis_bound;
  }
  return v;
}

double s_nis_steps(const MonteCarloFilterSummary& s) {
  return static_cast<double>(std::max<long>(1, s.nis.steps));
}

struct Judged {
  int filters = 2;
  std::vector<Verdict> sets;  // [set * filters + filter]
  // Seed sets whose verdict for filter f fails `pass`.
  int failures(int f, const std::function<bool(const Verdict&)>& pass) const {
    int n = 0;
    for (std::size_t i = static_cast<std::size_t>(f); i < sets.size(); i += filters)
      n += pass(sets[i]) ? 0 : 1;
    return n;
  }
  int set_count() const { return static_cast<int>(sets.size()) / filters; }
};

// Judges `sets` disjoint seed sets of kRunsPerSet runs, for each scale of the covariance.
std::vector<Judged> judge_sets(const Scenario& scenario, int sets,
                               const std::vector<double>& scales) {
  std::vector<Judged> out(scales.size());
  for (int set = 0; set < sets; ++set) {
    const auto first_seed = static_cast<std::uint64_t>(1 + set * kRunsPerSet);
    const SetMetrics all = monte_carlo(scenario, first_seed, kRunsPerSet, scales);
    for (std::size_t s = 0; s < scales.size(); ++s) {
      const std::vector<MonteCarloFilterSummary> summary = summarize_monte_carlo(all[s]);
      for (std::size_t f = 0; f < summary.size(); ++f) {
        EXPECT_EQ(summary[f].diverged, 0) << summary[f].name << " seeds from " << first_seed;
        const Verdict v = judge(summary[f], all[s], f);
        std::cout << "[ measured ] " << scenario.name << " " << summary[f].name << " x" << scales[s]
                  << " seeds " << first_seed << "..." << first_seed + kRunsPerSet - 1
                  << ": steps in band " << v.steps_in_band << " (" << v.steps_judged
                  << " steps, bound " << static_cast<double>(v.steps_bound) / v.steps_judged
                  << "), ANEES " << v.anees << " +- " << v.anees_se << ", ANIS " << v.anis
                  << " band [" << v.anis_band.lower << ", " << v.anis_band.upper
                  << "], NIS in band " << v.nis_in_band << " (bound "
                  << static_cast<double>(v.nis_bound) / s_nis_steps(summary[f]) << ")\n";
        out[s].sets.push_back(v);
      }
    }
  }
  return out;
}

// Failures allowed among n judged sets: more happen to a consistent filter with
// probability below 0.2 % (each set failing with probability at most kAlpha): 0 of 1 set,
// 1 of 4.
int allowed_failures(int n) {
  int f = 0;
  while (binomial_upper_tail(n, f, kAlpha) > 2e-3) ++f;
  return f;
}

#if defined(SLAMLAB_UNDER_ASAN)
constexpr int kSeedSets = 1;  // about 5x slower: the old test's 50 runs
#else
constexpr int kSeedSets = 4;
#endif

const std::vector<double> kScales{1.0, 0.75, 1.25};
// The car: 2 sets (1 under the sanitizers), no power check (the seed scenarios carry it).
#if defined(SLAMLAB_UNDER_ASAN)
constexpr int kCarSeedSets = 1;
#else
constexpr int kCarSeedSets = 2;
#endif

// The seed scenarios with their verdicts, run once for all the tests below.
const std::vector<Judged>& localization() {
  static const std::vector<Judged> j =
      judge_sets(load("seed-localization.json"), kSeedSets, kScales);
  return j;
}
const std::vector<Judged>& slam_from_zero_covariance() {
  // The map is anchored to the start pose: the filter cannot observe where the robot
  // started, only where it is relative to the landmarks it mapped from there. With a
  // nonzero Sigma_0 and the estimate starting at the true pose, that initial uncertainty
  // stays in P but never shows in the error, and the SLAM NEES is far too low. Zero Sigma_0
  // is the consistent SLAM set-up; set here whatever the file says.
  static const std::vector<Judged> j = [] {
    Scenario s = load("seed-slam.json");
    s.sim.robot.initial_cov.setZero();
    return judge_sets(s, kSeedSets, kScales);
  }();
  return j;
}

const std::vector<Judged>& car_slam_from_zero_covariance() {
  // The car of scenarios/car-slam.json (the Victoria Park car's model): the same checks with
  // the other motion model, from zero Sigma_0 as above.
  static const std::vector<Judged> j = [] {
    Scenario s = load("car-slam.json");
    s.sim.robot.initial_cov.setZero();
    return judge_sets(s, kCarSeedSets, {1.0});
  }();
  return j;
}

const auto kSteps = [](const Verdict& v) { return v.steps_pass; };
const auto kAnees = [](const Verdict& v) { return v.anees_pass; };
const auto kAnis = [](const Verdict& v) { return v.anis_pass; };

// EKF and UKF are judged apart, over the seed sets (on one set they fail together: their
// estimates are nearly the same).
void expect_consistent(const Judged& j) {
  const int allowed = allowed_failures(j.set_count());
  for (int f = 0; f < j.filters; ++f) {
    SCOPED_TRACE(f == 0 ? "ekf" : "ukf");
    EXPECT_LE(j.failures(f, kSteps), allowed) << "of " << j.set_count() << " seed sets";
    EXPECT_LE(j.failures(f, kAnees), allowed) << "of " << j.set_count() << " seed sets";
    EXPECT_LE(j.failures(f, kAnis), allowed) << "of " << j.set_count() << " seed sets";
  }
}

// A covariance 25 % off fails the checks taken together in every seed set; the NIS check,
// whose steps are independent, fails it alone in every set.
void expect_inconsistent(const Judged& j) {
  const auto all = [](const Verdict& v) { return v.steps_pass && v.anees_pass && v.anis_pass; };
  for (int f = 0; f < j.filters; ++f) {
    SCOPED_TRACE(f == 0 ? "ekf" : "ukf");
    EXPECT_EQ(j.failures(f, all), j.set_count());
    EXPECT_EQ(j.failures(f, kAnis), j.set_count());
  }
}

TEST(Consistency, SeedLocalization) { expect_consistent(localization()[0]); }

TEST(Consistency, SeedSlamWithZeroInitialCovariance) {
  expect_consistent(slam_from_zero_covariance()[0]);
}

TEST(Consistency, CarSlamWithZeroInitialCovariance) {
  expect_consistent(car_slam_from_zero_covariance()[0]);
}

TEST(ConsistencyTestsHavePower, OverconfidentByAQuarterFails) {
  expect_inconsistent(localization()[1]);
  expect_inconsistent(slam_from_zero_covariance()[1]);
}

TEST(ConsistencyTestsHavePower, UnderconfidentByAQuarterFails) {
  expect_inconsistent(localization()[2]);
  expect_inconsistent(slam_from_zero_covariance()[2]);
}

RunRecord run_ekf_and_ukf(const Scenario& s) {
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = {"ekf", "ukf"};
  options.unscented = s.unscented;
  return run_filters(s.sim, simulate(s.sim), options);
}

TEST(NeesRule, ASingularStartIsUndefinedNotHuge) {
  // Zero initial covariance and no additive process noise: P is zero at step 0 and, with
  // two control noises driving three pose coordinates, of rank 2 at step 1. Its NEES there
  // would be e^T P^-1 e over a direction P holds only by rounding.
  Scenario s = load("seed-slam.json");
  s.sim.robot.initial_cov.setZero();
  s.sim.robot.process_noise_cov.setZero();
  const RunRecord record = run_ekf_and_ukf(s);
  for (const FilterTrack& t : record.filters) {
    SCOPED_TRACE(t.name);
    ASSERT_EQ(t.status, TrackStatus::kOk);
    const FilterMetrics m = compute_metrics(record, t);
    EXPECT_EQ(m.nees_undefined_steps, 2);
    EXPECT_TRUE(std::isnan(m.nees[0]));
    EXPECT_TRUE(std::isnan(m.nees[1]));
    EXPECT_GT(correlation_condition_number(t.pose_cov[1]), kMaxNeesConditionNumber);
    EXPECT_FALSE(std::isnan(m.nees[2]));
    ASSERT_TRUE(m.anees.has_value());
    EXPECT_LT(*m.anees, 10.0);
    // What the rule leaves out: where a Cholesky factor exists, a value no consistent
    // filter gives (the EKF's step 1 gives about 3e10).
    const Eigen::LLT<Eigen::Matrix3d> llt(t.pose_cov[1]);
    if (llt.info() == Eigen::Success) {
      Eigen::Vector3d e = record.true_pose[1] - t.mean[1];
      e(2) = angle_diff(record.true_pose[1](2), t.mean[1](2));
      std::cout << "[ measured ] " << t.name << ": step 1 NEES without the rule "
                << llt.matrixL().solve(e).squaredNorm() << ", ANEES with it " << *m.anees << "\n";
    }
    EXPECT_GT(m.nis.steps, 0);
  }
}

TEST(SeedSlam, LandmarkErrorsAreAboutACentimetre) {
  // The lab report's Table 2: every landmark mapped to about a centimetre.
  const Scenario s = load("seed-slam.json");
  const RunRecord record = run_ekf_and_ukf(s);
  for (const FilterTrack& t : record.filters) {
    SCOPED_TRACE(t.name);
    ASSERT_EQ(t.status, TrackStatus::kOk);
    const FilterMetrics m = compute_metrics(record, t);
    EXPECT_EQ(m.landmarks_mapped, static_cast<int>(s.sim.landmarks.size()));
    for (const LandmarkError& l : m.landmarks) {
      EXPECT_TRUE(l.mapped) << "landmark " << l.id;
      EXPECT_LT(l.error_m, 0.03) << "landmark " << l.id;
    }
    ASSERT_TRUE(m.landmark_rmse_m.has_value());
    EXPECT_LT(*m.landmark_rmse_m, 0.015);
    std::cout << "[ measured ] " << t.name << ": landmark RMSE " << *m.landmark_rmse_m << " m\n";
  }
}

TEST(CarSlam, MapsEveryTreeToDecimetresAndClosesTheLoop) {
  Scenario s = load("car-slam.json");
  const RunRecord record = run_ekf_and_ukf(s);
  for (const FilterTrack& t : record.filters) {
    SCOPED_TRACE(t.name);
    ASSERT_EQ(t.status, TrackStatus::kOk);
    const FilterMetrics m = compute_metrics(record, t);
    EXPECT_EQ(m.landmarks_mapped, static_cast<int>(s.sim.landmarks.size()));
    ASSERT_TRUE(m.landmark_rmse_m.has_value());
    EXPECT_LT(*m.landmark_rmse_m, 0.3);
    EXPECT_LT(m.position_rmse_m, 0.3);
    EXPECT_LT(m.heading_rmse_rad, 0.01);
    std::cout << "[ measured ] car-slam " << t.name << ": position RMSE " << m.position_rmse_m
              << " m, landmark RMSE " << *m.landmark_rmse_m << " m\n";
  }
  // The car came back to where it started: the path was driven, not cut short.
  EXPECT_LT(record.true_pose.back().head<2>().norm(), 5.0);
}

}  // namespace
}  // namespace slamlab
