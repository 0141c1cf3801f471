// The simulated world: the waypoint controller, the run loop's bounds, the sensor's range,
// the seeded random streams, and determinism (same seed, same bytes) through to the results
// files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/angles.hpp"
#include "core/motion_model.hpp"
#include "core/random.hpp"
#include "metrics/metrics.hpp"
#include "results/results.hpp"
#include "scenario/scenario.hpp"
#include "sim/controller.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"

namespace slamlab {
namespace {

Scenario load(const std::string& file) {
  return load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/" + file);
}

// Bit-for-bit equality of doubles (== would equate 0.0 and -0.0 and fail on NaN).
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <typename Derived>
bool same_bits(const Eigen::MatrixBase<Derived>& a, const Eigen::MatrixBase<Derived>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index r = 0; r < a.rows(); ++r)
    for (Eigen::Index c = 0; c < a.cols(); ++c)
      if (!same_bits(a(r, c), b(r, c))) return false;
  return true;
}

bool same_runs(const SimulatedRun& a, const SimulatedRun& b) {
  if (a.steps.size() != b.steps.size() || a.path_completed != b.path_completed) return false;
  for (std::size_t k = 0; k < a.steps.size(); ++k) {
    const SimStep &x = a.steps[k], &y = b.steps[k];
    if (!same_bits(x.t_s, y.t_s) || !same_bits(x.command.v_mps, y.command.v_mps) ||
        !same_bits(x.command.omega_radps, y.command.omega_radps) ||
        !same_bits(x.true_pose, y.true_pose) || x.scan.size() != y.scan.size()) {
      return false;
    }
    for (std::size_t i = 0; i < x.scan.size(); ++i) {
      if (x.scan[i].landmark_id != y.scan[i].landmark_id ||
          !same_bits(x.scan[i].range_m, y.scan[i].range_m) ||
          !same_bits(x.scan[i].bearing_rad, y.scan[i].bearing_rad)) {
        return false;
      }
    }
  }
  return true;
}

SimulationOptions noiseless(const std::vector<Eigen::Vector2d>& waypoints, int loops = 1) {
  SimulationOptions sim;
  sim.dt_s = 0.1;
  sim.duration_s = 600.0;
  sim.robot.speed_mps = 0.5;
  sim.robot.max_turn_rate_radps = 0.8;
  sim.sensor.max_range_m = 1.0;
  sim.path.waypoints_m = waypoints;
  sim.path.tolerance_m = 0.1;
  sim.path.loops = loops;
  return sim;
}

const std::vector<Eigen::Vector2d> kSquare{{2, 0}, {2, 2}, {0, 2}, {0, 0}};

// Indices of the waypoints in the order the true path comes within tolerance of them.
std::vector<int> visits(const SimulatedRun& run, const PathOptions& path) {
  std::vector<int> order;
  int next = 0;
  for (const SimStep& s : run.steps) {
    const int n = static_cast<int>(path.waypoints_m.size());
    if ((s.true_pose.head<2>() - path.waypoints_m[static_cast<std::size_t>(next % n)]).norm() <=
        path.tolerance_m) {
      order.push_back(next % n);
      ++next;
    }
  }
  return order;
}

// ---------------------------------------------------------------------------------------
// Controller and run loop

TEST(WaypointController, ReachesEveryWaypointInOrderAndStops) {
  const SimulationOptions sim = noiseless(kSquare);
  const SimulatedRun run = simulate(sim);
  EXPECT_TRUE(run.path_completed);
  EXPECT_EQ(visits(run, sim.path), (std::vector<int>{0, 1, 2, 3}));
  // It stops where the path ends instead of running to the duration bound.
  EXPECT_LT((run.steps.back().true_pose.head<2>() - kSquare.back()).norm(), sim.path.tolerance_m);
  EXPECT_LT(run.steps.back().t_s, 60.0);
}

TEST(WaypointController, RespectsTheTurnRateLimit) {
  const SimulationOptions sim = noiseless(kSquare);
  const SimulatedRun run = simulate(sim);
  bool saturated = false;
  for (std::size_t k = 1; k < run.steps.size(); ++k) {
    const double omega = run.steps[k].command.omega_radps;
    EXPECT_LE(std::abs(omega), sim.robot.max_turn_rate_radps) << "step " << k;
    EXPECT_EQ(run.steps[k].command.v_mps, sim.robot.speed_mps);
    saturated = saturated || std::abs(omega) == sim.robot.max_turn_rate_radps;
  }
  EXPECT_TRUE(saturated);  // the square's corners need the full rate: the limit was tested
}

TEST(WaypointController, DrivesTheListLoopsTimes) {
  const SimulationOptions sim = noiseless(kSquare, 3);
  const SimulatedRun run = simulate(sim);
  EXPECT_TRUE(run.path_completed);
  EXPECT_EQ(visits(run, sim.path), (std::vector<int>{0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3}));

  WaypointController c(sim.path, sim.robot.speed_mps, sim.robot.max_turn_rate_radps);
  Pose2 pose(0.5, 0.0, 0.0);
  int steps = 0;
  while (auto u = c.command(pose, 0.1)) {
    pose = motion_step(pose, *u, 0.1);
    ASSERT_LT(++steps, 100000);
  }
  EXPECT_TRUE(c.done());
  EXPECT_EQ(c.completed_loops(), 3);
  EXPECT_FALSE(c.command(pose, 0.1).has_value());  // stays done
}

TEST(WaypointController, SkipsWaypointsAlreadyWithinTolerance) {
  PathOptions path;
  path.waypoints_m = {{0.0, 0.0}, {0.05, 0.0}, {1.0, 0.0}};
  path.tolerance_m = 0.1;
  WaypointController c(path, 0.5, 1.0);
  ASSERT_TRUE(c.command(Pose2::Zero(), 0.1).has_value());
  EXPECT_EQ(c.current_waypoint(), 2);
}

TEST(WaypointController, APathAllWithinToleranceEndsAtOnceHoweverManyLoops) {
  // Every lap is skipped in one call: the first full lap ends the path, as all the laps
  // after it would, instead of a billion checks.
  PathOptions path;
  path.waypoints_m = {{0.0, 0.0}, {0.05, 0.0}, {0.0, 0.05}};
  path.tolerance_m = 0.1;
  path.loops = 1000000000;
  WaypointController c(path, 0.5, 1.0);
  EXPECT_FALSE(c.command(Pose2::Zero(), 0.1).has_value());
  EXPECT_TRUE(c.done());
  EXPECT_EQ(c.completed_loops(), path.loops);
}

TEST(Simulation, AStepCountBeyondTheLimitIsRefused) {
  SimulationOptions sim = noiseless(kSquare);
  sim.duration_s = 1e19;
  EXPECT_THROW(simulate(sim), std::invalid_argument);
  sim.duration_s = 10.0;
  sim.dt_s = 1e-300;
  EXPECT_THROW(simulate(sim), std::invalid_argument);
}

TEST(Simulation, DurationBoundsTheRun) {
  SimulationOptions sim = noiseless(kSquare);
  sim.duration_s = 2.0;
  const SimulatedRun run = simulate(sim);
  EXPECT_FALSE(run.path_completed);
  ASSERT_EQ(run.steps.size(), 21u);  // t = 0, 0.1, ..., 2.0
  EXPECT_EQ(run.steps.back().t_s, 2.0);
  EXPECT_EQ(run.steps.front().t_s, 0.0);
}

TEST(Simulation, SeesExactlyTheLandmarksWithinMaxRange) {
  Scenario s = load("seed-localization.json");
  const SimulatedRun run = simulate(s.sim);
  int seen = 0, missed_inside = 0;
  for (const SimStep& step : run.steps) {
    for (const Landmark& l : s.sim.landmarks) {
      const double d = (Eigen::Vector2d(l.x_m, l.y_m) - step.true_pose.head<2>()).norm();
      bool in_scan = false;
      for (const Sighting& o : step.scan) in_scan = in_scan || o.landmark_id == l.id;
      if (in_scan) {
        ++seen;
        EXPECT_LE(d, s.sim.sensor.max_range_m) << "landmark " << l.id << " at t " << step.t_s;
      } else if (d <= s.sim.sensor.max_range_m) {
        ++missed_inside;
      }
    }
    for (const Sighting& o : step.scan) {
      EXPECT_GT(o.bearing_rad, -kPi);
      EXPECT_LE(o.bearing_rad, kPi);
    }
  }
  EXPECT_GT(seen, 100);
  EXPECT_EQ(missed_inside, 0);
}

// Range noise larger than a landmark's distance would read as a negative range, which every
// reader (the log's included) refuses: the sensor reports 0 m instead, and the bearing keeps
// its own noise.
TEST(Simulation, ARangeNoiseLargerThanTheDistanceReadsAsZeroNotNegative) {
  const Pose2 pose(1.0, 2.0, 0.3);
  const std::vector<Landmark> landmarks{{7, 1.05, 2.0, 0}, {8, 3.0, 2.0, 0}};
  SensorOptions sensor;
  sensor.max_range_m = 5.0;
  const Eigen::Matrix2d noise_sqrt = Eigen::Vector2d(0.3, 0.01).asDiagonal();
  RandomStream noise(4, 9);
  int zero = 0, far_below_true = 0;
  for (int i = 0; i < 2000; ++i) {
    for (const Sighting& o : scan_landmarks(pose, landmarks, sensor, noise_sqrt, &noise)) {
      ASSERT_GE(o.range_m, 0.0) << "draw " << i << ", landmark " << o.landmark_id;
      if (o.landmark_id == 7 && o.range_m == 0.0) ++zero;
      if (o.landmark_id == 8 && o.range_m < 2.0 - 0.9) ++far_below_true;
    }
  }
  // P(0.05 + N(0, 0.3^2) < 0) = 0.43: about 870 of 2000, never none.
  EXPECT_GT(zero, 700);
  EXPECT_LT(zero, 1050);
  // The far landmark's noise is untouched: 3 sigma below its range is rare.
  EXPECT_LT(far_below_true, 10);
}

// ---------------------------------------------------------------------------------------
// Random streams

TEST(RandomStream, EngineIsTheStandardMt19937_64) {
  // C++ [rand.predef]: the 10000th output of a default-constructed mt19937_64.
  std::mt19937_64 engine;
  engine.discard(9999);
  EXPECT_EQ(engine(), 9981545732273789042ULL);
}

TEST(RandomStream, NormalHasMeanZeroAndVarianceOne) {
  RandomStream rng(1, 1);
  constexpr int n = 1000000;
  double sum = 0.0, sq = 0.0, fourth = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    sum += x;
    sq += x * x;
    fourth += x * x * x * x;
  }
  const double mean = sum / n;
  const double var = sq / n - mean * mean;
  // CLT: sd(mean) = 1 / sqrt(n) = 1e-3, sd(var) = sqrt(2 / n) = 1.4e-3, sd(E x^4) =
  // sqrt(96 / n) = 9.8e-3; five standard deviations each.
  EXPECT_NEAR(mean, 0.0, 5e-3);
  EXPECT_NEAR(var, 1.0, 7.1e-3);
  EXPECT_NEAR(fourth / n, 3.0, 4.9e-2);
}

TEST(RandomStream, UniformIsInTheHalfOpenUnitInterval) {
  RandomStream rng(2, 1);
  constexpr int n = 1000000;
  double sum = 0.0, lo = 1.0, hi = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  EXPECT_NEAR(sum / n, 0.5, 5 * 0.2887 / 1000);  // sd of U(0,1) is 1/sqrt(12)
  EXPECT_LT(lo, 1e-4);
  EXPECT_GT(hi, 1.0 - 1e-4);
}

TEST(RandomStream, StreamsAreReproducibleAndIndependent) {
  RandomStream a(7, 1), b(7, 1), c(7, 2), d(8, 1);
  int same_c = 0, same_d = 0;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    same_c += x == c.next_u64();
    same_d += x == d.next_u64();
  }
  EXPECT_EQ(same_c, 0);
  EXPECT_EQ(same_d, 0);
}

// ---------------------------------------------------------------------------------------
// Determinism through to the results files

TEST(Determinism, SameSeedSameBytes) {
  const Scenario s = load("seed-slam.json");
  const SimulatedRun run1 = simulate(s.sim);
  const SimulatedRun run2 = simulate(s.sim);
  EXPECT_TRUE(same_runs(run1, run2));

  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = {"ekf", "ukf", "dr"};
  options.unscented = s.unscented;
  RunRecord r1 = run_filters(s.sim, run1, options);
  RunRecord r2 = run_filters(s.sim, run2, options);
  ASSERT_EQ(r1.filters.size(), r2.filters.size());
  for (std::size_t f = 0; f < r1.filters.size(); ++f) {
    const FilterTrack &a = r1.filters[f], &b = r2.filters[f];
    SCOPED_TRACE(a.name);
    ASSERT_EQ(a.mean.size(), b.mean.size());
    for (std::size_t k = 0; k < a.mean.size(); ++k) {
      ASSERT_TRUE(same_bits(a.mean[k], b.mean[k])) << "step " << k;
      ASSERT_TRUE(same_bits(a.pose_cov[k], b.pose_cov[k])) << "step " << k;
    }
    ASSERT_EQ(a.snapshots.size(), b.snapshots.size());
    const auto &ma = a.snapshots.back().landmarks, &mb = b.snapshots.back().landmarks;
    ASSERT_EQ(ma.size(), mb.size());
    for (std::size_t i = 0; i < ma.size(); ++i) {
      EXPECT_TRUE(same_bits(ma[i].mean_m, mb[i].mean_m));
      EXPECT_TRUE(same_bits(ma[i].cov_m2, mb[i].cov_m2));
    }
  }

  // The results files, with the one timing number (runtime per step) zeroed: it measures
  // the machine, not the estimate.
  auto metrics_of = [](const RunRecord& r) {
    std::vector<FilterMetrics> m;
    for (const FilterTrack& t : r.filters) {
      m.push_back(compute_metrics(r, t));
      m.back().runtime_us_per_step = 0.0;
    }
    return m;
  };
  const std::vector<FilterMetrics> m1 = metrics_of(r1), m2 = metrics_of(r2);
  EXPECT_EQ(metrics_json(r1, m1), metrics_json(r2, m2));
  EXPECT_EQ(landmarks_csv(m1), landmarks_csv(m2));
  EXPECT_EQ(trajectory_csv(r1, m1), trajectory_csv(r2, m2));
  EXPECT_GT(trajectory_csv(r1, m1).size(), 1000u);
}

TEST(Determinism, DifferentSeedsDiffer) {
  Scenario s = load("seed-slam.json");
  const SimulatedRun run1 = simulate(s.sim);
  s.sim.seed += 1;
  const SimulatedRun run2 = simulate(s.sim);
  EXPECT_FALSE(same_runs(run1, run2));
  ASSERT_GT(run1.steps.size(), 2u);
  ASSERT_GT(run2.steps.size(), 2u);
  EXPECT_FALSE(same_bits(run1.steps[1].true_pose, run2.steps[1].true_pose));
}

}  // namespace
}  // namespace slamlab
