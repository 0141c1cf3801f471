// Statistical consistency (Bar-Shalom et al. 2001, section 5.4.2): over N seeded Monte-Carlo
// runs of the seed scenarios, the average pose NEES of EKF and UKF lies in the 95% chi-square
// interval of an N-run average, and most steps do too; and the lab exercise's SLAM map accuracy.
#include <gtest/gtest.h>

#include <iostream>
#include <string>
#include <vector>

#include "metrics/chi_square.hpp"
#include "metrics/metrics.hpp"
#include "metrics/montecarlo.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"

namespace slamlab {
namespace {

constexpr int kRuns = 50;

Scenario load(const std::string& file) {
  return load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/" + file);
}

std::vector<MonteCarloFilterSummary> monte_carlo(const Scenario& scenario, int runs) {
  std::vector<std::vector<FilterMetrics>> all;
  FilterRunOptions options;
  options.problem = scenario.problem;
  options.filters = {"ekf", "ukf"};
  options.unscented = scenario.unscented;
  options.snapshot_every = 1 << 30;  // only the final map is needed
  for (int i = 0; i < runs; ++i) {
    SimulationOptions sim = scenario.sim;
    sim.seed = static_cast<std::uint64_t>(i + 1);
    const RunRecord record = run_filters(sim, simulate(sim), options);
    std::vector<FilterMetrics> metrics;
    for (const FilterTrack& t : record.filters) metrics.push_back(compute_metrics(record, t));
    all.push_back(std::move(metrics));
  }
  return summarize_monte_carlo(all);
}

void expect_consistent(const std::vector<MonteCarloFilterSummary>& summary) {
  ASSERT_EQ(summary.size(), 2u);
  const ChiSquareBand band = chi_square_band(3, kRuns);
  for (const MonteCarloFilterSummary& s : summary) {
    SCOPED_TRACE(s.name);
    EXPECT_EQ(s.runs, kRuns);
    EXPECT_EQ(s.diverged, 0);
    EXPECT_DOUBLE_EQ(s.band.lower, band.lower);
    EXPECT_DOUBLE_EQ(s.band.upper, band.upper);
    ASSERT_TRUE(s.anees.has_value());
    ASSERT_TRUE(s.steps_in_band.has_value());
    EXPECT_TRUE(band.contains(*s.anees))
        << "ANEES " << *s.anees << " outside [" << band.lower << ", " << band.upper << "]";
    EXPECT_GE(*s.steps_in_band, 0.8);
    std::cout << "[ measured ] " << s.name << ": ANEES " << *s.anees << " over " << s.runs
              << " runs, steps in band " << *s.steps_in_band << ", band [" << band.lower << ", "
              << band.upper << "]\n";
  }
}

TEST(Consistency, SeedLocalizationNeesIsInTheChiSquareBand) {
  expect_consistent(monte_carlo(load("seed-localization.json"), kRuns));
}

TEST(Consistency, SeedSlamWithZeroInitialCovarianceNeesIsInTheChiSquareBand) {
  // The map is anchored to the start pose: the filter cannot observe where the robot
  // started, only where it is relative to the landmarks it mapped from there. With a nonzero
  // Sigma_0 and the estimate starting at the true pose, that initial uncertainty stays in P
  // but never shows in the error, and the SLAM NEES is far too low (ANEES about 1.1 with
  // pose_std 0.01; with Sigma_0 = 0 about 3.0 over 100 runs, 2.75 over seeds 1..50). Zero
  // Sigma_0 is the consistent SLAM set-up; set here whatever the file says.
  Scenario s = load("seed-slam.json");
  s.sim.robot.initial_cov.setZero();
  expect_consistent(monte_carlo(s, kRuns));
}

TEST(SeedSlam, LandmarkErrorsAreAboutACentimetre) {
  // The lab report's Table 2: every landmark mapped to about a centimetre.
  const Scenario s = load("seed-slam.json");
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = {"ekf", "ukf"};
  options.unscented = s.unscented;
  const RunRecord record = run_filters(s.sim, simulate(s.sim), options);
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

}  // namespace
}  // namespace slamlab
