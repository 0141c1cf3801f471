// The smoother `graph` as an estimator: against the EKF on the seed SLAM run, the
// consistency of its smoothed trajectory over Monte Carlo runs, incremental re-solving, and the
// run loop's use of the smoothed estimate.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <iostream>
#include <numeric>
#include <string>
#include <vector>

#include "core/estimator_registry.hpp"
#include "core/graph_slam.hpp"
#include "metrics/metrics.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"
#include "support/sanitizers.hpp"

namespace slamlab {
namespace {

Scenario load(const std::string& file) {
  return load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/" + file);
}

RunRecord run(const Scenario& s, std::uint64_t seed, const std::vector<std::string>& filters,
              int resolve_every = 0) {
  SimulationOptions sim = s.sim;
  sim.seed = seed;
  sim.estimators.graph.resolve_every = resolve_every;
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = filters;
  options.unscented = s.unscented;
  options.snapshot_every = 1 << 30;  // the final map only
  return run_filters(sim, simulate(sim), options);
}

TEST(GraphSmoother, IsInTheRegistryForSlamOnly) {
  EXPECT_TRUE(estimator_solves("graph", Problem::kSlam));
  EXPECT_FALSE(estimator_solves("graph", Problem::kLocalization));
  EstimatorSetup setup;
  setup.association.method = AssociationMethod::kNearest;
  std::string why;
  EXPECT_EQ(make_estimator("graph", setup, &why), nullptr);
  EXPECT_NE(why.find("known"), std::string::npos) << why;
  setup.association.method = AssociationMethod::kKnown;
  setup.graph.resolve_every = -1;
  EXPECT_EQ(make_estimator("graph", setup, &why), nullptr);
  EXPECT_NE(why.find("resolve_every"), std::string::npos) << why;
}

// On the same sightings the smoother and the EKF agree closely. Their maps are about equally
// good: with a linear model the filter's final map would be the smoother's; over 50 seeds
// (README, "The smoother") the smoother's landmark RMSE is within 2 % of the EKF's, so the
// test allows 10 % on these 6.
TEST(GraphSmoother, CloseToTheEkfAndItsMapNoWorse) {
  const Scenario s = load("seed-slam.json");
  const int seeds = 6;
  double ekf_sum = 0.0, graph_sum = 0.0;
  for (int i = 0; i < seeds; ++i) {
    const RunRecord record = run(s, 100 + static_cast<std::uint64_t>(i), {"ekf", "graph"});
    ASSERT_EQ(record.filters.size(), 2u);
    const FilterTrack& ekf = record.filters[0];
    const FilterTrack& graph = record.filters[1];
    ASSERT_EQ(graph.status, TrackStatus::kOk) << graph.reason;
    ASSERT_EQ(graph.mean.size(), ekf.mean.size());
    // The last pose: the filter's and the smoother's estimates coincide in expectation.
    const Eigen::Vector2d d = graph.mean.back().head<2>() - ekf.mean.back().head<2>();
    EXPECT_LT(d.norm(), 0.02) << "seed " << 100 + i;
    const FilterMetrics me = compute_metrics(record, ekf);
    const FilterMetrics mg = compute_metrics(record, graph);
    ASSERT_TRUE(me.landmark_rmse_m && mg.landmark_rmse_m);
    EXPECT_EQ(mg.landmarks_mapped, static_cast<int>(s.sim.landmarks.size()));
    ekf_sum += *me.landmark_rmse_m;
    graph_sum += *mg.landmark_rmse_m;
    // The smoothed path uses the later sightings too: closer to the truth than the filtered.
    EXPECT_LT(mg.position_rmse_m, me.position_rmse_m) << "seed " << 100 + i;
  }
  std::cout << "[ measured ] landmark RMSE over " << seeds << " seeds: ekf " << ekf_sum / seeds
            << " m, graph " << graph_sum / seeds << " m\n";
  EXPECT_LE(graph_sum, 1.1 * ekf_sum);
}

// The mean over runs of each run's ANEES of the smoothed trajectory, against 3 with the spread
// of the per-run values (the steps of one run are not independent; the runs are), at 3.29
// standard errors (0.1 % for a consistent estimator).
TEST(GraphSmoother, SmoothedTrajectoryIsConsistent) {
  SLAMLAB_SKIP_UNDER_SANITIZERS();
  const Scenario s = load("seed-slam.json");
  const int runs = 40;
  std::vector<double> anees;
  for (int i = 0; i < runs; ++i) {
    const RunRecord record = run(s, 1000 + static_cast<std::uint64_t>(i), {"graph"});
    ASSERT_EQ(record.filters[0].status, TrackStatus::kOk) << record.filters[0].reason;
    const FilterMetrics m = compute_metrics(record, record.filters[0]);
    ASSERT_TRUE(m.anees.has_value());
    anees.push_back(*m.anees);
  }
  const double mean = std::accumulate(anees.begin(), anees.end(), 0.0) / runs;
  double var = 0.0;
  for (double a : anees) var += (a - mean) * (a - mean);
  const double se = std::sqrt(var / (runs - 1) / runs);
  std::cout << "[ measured ] graph ANEES over " << runs << " runs: " << mean << " (se " << se
            << ")\n";
  EXPECT_LT(std::abs(mean - 3.0), 3.29 * se);
  // And it has power: an estimate with covariances 25 % small would be far out.
  EXPECT_GT(std::abs(mean / 0.75 - 3.0), 3.29 * se);
}

// Re-solving every K steps changes the estimate made as the run goes, not the final answer
// (the last solve starts from a better guess and converges to the same minimum).
TEST(GraphSmoother, IncrementalResolvesReachTheSameSmoothedEstimate) {
  const Scenario s = load("seed-slam.json");
  const RunRecord once = run(s, 7, {"graph"}, 0);
  const RunRecord every = run(s, 7, {"graph"}, 100);
  const FilterTrack& a = once.filters[0];
  const FilterTrack& b = every.filters[0];
  ASSERT_EQ(a.status, TrackStatus::kOk);
  ASSERT_EQ(b.status, TrackStatus::kOk);
  double worst = 0.0;
  for (std::size_t k = 0; k < a.mean.size(); ++k) {
    worst = std::max(worst, (a.mean[k].head<2>() - b.mean[k].head<2>()).norm());
  }
  EXPECT_LT(worst, 1e-4);
}

// Directly: nodes only where scans with sightings arrive, the estimate between them from the
// accumulated motion, and a re-solve every K updates.
TEST(GraphSmoother, OnePoseNodePerScanAndResolvesEveryK) {
  EstimatorSetup setup;
  setup.noise.control_cov = Eigen::Vector2d(1e-4, 1e-4).asDiagonal();
  setup.noise.process_cov = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
  setup.noise.sensor_cov = Eigen::Vector2d(1e-4, 1e-4).asDiagonal();
  setup.graph.resolve_every = 5;
  GraphSlam g(setup);
  const Scan seen = {Sighting{3, 1.0, 0.5, 0}};
  int updates = 0;
  for (int k = 0; k < 40; ++k) {
    if (k > 0) {
      ASSERT_TRUE(g.predict(Control{0.1, 0.05}, 0.1));
    }
    ASSERT_TRUE(g.update(k % 4 == 0 ? seen : Scan{}));
    ++updates;
  }
  EXPECT_EQ(g.pose_node_count(), 10);  // the scans at k = 0, 4, ..., 36; k = 0 uses the start
  EXPECT_EQ(g.solve_count(), updates / 5);
  EXPECT_EQ(g.landmark_count(), 1);
  Status status = Status::failure("not called");
  const std::optional<SmoothedEstimate> smoothed = g.finish(&status);
  ASSERT_TRUE(status) << status.reason();
  ASSERT_TRUE(smoothed.has_value());
  EXPECT_EQ(smoothed->mean.size(), 40u);
  EXPECT_EQ(smoothed->landmarks.size(), 1u);
  EXPECT_FALSE(smoothed->notes.empty());
  // The pose covariance grows between nodes and is positive definite everywhere but the start.
  for (std::size_t k = 1; k < smoothed->pose_cov.size(); ++k) {
    EXPECT_GT(smoothed->pose_cov[k].determinant(), 0.0) << "step " << k;
  }
}

}  // namespace
}  // namespace slamlab
