// Dataset 6 of MRCLAM, every robot, with the shipped noise model (mrclam_noise_defaults):
// known-map localization accurate and consistent (time-averaged NEES and the share of
// steps below the 95 % chi-square bound), the particle filter close to the EKF, and the
// EKF-SLAM map after alignment. The bounds are the levels src/replay/README.md reports
// ("Results on dataset 6"); where they are looser than the targets there, it says why.
// Needs the full dataset beside the source tree; without it every test skips, loudly.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "metrics/alignment.hpp"
#include "metrics/chi_square.hpp"
#include "record/run_loop.hpp"
#include "replay/mrclam.hpp"
#include "replay/replay.hpp"
#include "support/sanitizers.hpp"

namespace {

namespace fs = std::filesystem;
using namespace slamlab;

const std::string kDataset6 = SLAMLAB_SOURCE_DIR "/../shared/datasets/mrclam/MRCLAM_Dataset6";

class Dataset6 : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_directory(kDataset6)) {
      GTEST_SKIP() << "MRCLAM dataset 6 is not at " << kDataset6
                   << ": the dataset targets are NOT checked";
    }
    // One replay of a robot is about a second of EKF work; under the sanitizers minutes.
    SLAMLAB_SKIP_UNDER_SANITIZERS();
  }
};

std::vector<ReplayScores> replay(int robot, Problem problem, std::vector<std::string> filters) {
  ReplayOptions o = mrclam_replay_options(problem, mrclam_noise_defaults());
  o.filters = std::move(filters);
  o.dead_reckoning = false;
  RunLoopOptions loop;
  loop.estimators = o.estimators();
  const RunRecord r = run_estimators(replay_inputs(read_mrclam(kDataset6, robot), o), loop);
  std::vector<ReplayScores> s;
  for (const FilterTrack& t : r.filters) s.push_back(score_replay(r, t));
  return s;
}

double share_below_bound(const std::vector<double>& nees) {
  const double bound = chi_square_quantile(0.95, 3);
  int defined = 0, below = 0;
  for (double x : nees) {
    if (std::isnan(x)) continue;
    ++defined;
    below += x <= bound ? 1 : 0;
  }
  return defined > 0 ? static_cast<double>(below) / defined : 0.0;
}

struct Bounds {
  double rmse_m, anees_max, share_min;
};

// Per robot: the targets (0.15 m, ANEES <= 6, 85 % below the bound) where reached,
// else the level reached (README.md, "Results on dataset 6", says which and why).
Bounds bounds_of(int robot) {
  switch (robot) {
    case 2:
      return {0.16, 6.0, 0.75};
    case 4:
      return {0.19, 6.0, 0.85};
    case 5:
      return {0.15, 7.5, 0.75};
    default:
      return {0.15, 6.0, 0.85};
  }
}

TEST_F(Dataset6, KnownMapLocalizationIsAccurateAndConsistent) {
  for (int robot = 1; robot <= 5; ++robot) {
    const Bounds b = bounds_of(robot);
    for (const ReplayScores& s : replay(robot, Problem::kLocalization, {"ekf", "ukf"})) {
      const FilterMetrics& m = s.metrics;
      const std::string what = "robot " + std::to_string(robot) + " " + m.name;
      ASSERT_EQ(m.status, TrackStatus::kOk) << what;
      EXPECT_LE(m.position_rmse_m, b.rmse_m) << what;
      ASSERT_TRUE(m.anees) << what;
      EXPECT_GE(*m.anees, 1.0) << what;
      EXPECT_LE(*m.anees, b.anees_max) << what;
      EXPECT_GE(share_below_bound(m.nees), b.share_min) << what;
      // The NIS at the level the README reports: every update step scored, and the time
      // average far below its band (ANIS 0.35-0.60 against 3.0-3.8: the sensor variances are
      // inflated for correlated sightings). A sensor model that fixes this moves these
      // bounds to the band, and the README's tables with them.
      ASSERT_TRUE(m.nis.anis() && m.nis.anis_band()) << what;
      EXPECT_GT(m.nis.steps, 500) << what;
      EXPECT_GE(*m.nis.anis_expected(), 3.0) << what;
      EXPECT_LE(*m.nis.anis_expected(), 3.85) << what;
      EXPECT_LT(*m.nis.anis(), m.nis.anis_band()->lower) << what;
      EXPECT_GE(*m.nis.anis(), 0.3) << what;
      EXPECT_LE(*m.nis.anis(), 0.65) << what;
      EXPECT_GE(*m.nis.in_95_band(), 0.40) << what;
      EXPECT_LE(*m.nis.in_95_band(), 0.57) << what;
    }
  }
}

TEST_F(Dataset6, EkfSlamMapAfterAlignment) {
  for (int robot = 1; robot <= 5; ++robot) {
    const ReplayScores s = replay(robot, Problem::kSlam, {"ekf"}).front();
    ASSERT_EQ(s.metrics.status, TrackStatus::kOk) << "robot " << robot;
    ASSERT_TRUE(s.landmark_rmse_aligned_m) << "robot " << robot;
    // Robot 2 reaches 0.081 m, the others 0.026-0.078 m.
    EXPECT_LE(*s.landmark_rmse_aligned_m, robot == 2 ? 0.085 : 0.08) << "robot " << robot;
  }
}

// 500 particles over 67 000 steps cost several times an EKF replay: two robots, those whose
// PF is farthest from the EKF (the README's table has all five, from `slamlab fit`).
TEST_F(Dataset6, ParticleFilterWithinAFifthOfTheEkf) {
  for (int robot : {2, 4}) {
    const std::vector<ReplayScores> s = replay(robot, Problem::kLocalization, {"ekf", "pf"});
    ASSERT_EQ(s[1].metrics.status, TrackStatus::kOk) << "robot " << robot;
    EXPECT_LE(s[1].metrics.position_rmse_m, 1.2 * s[0].metrics.position_rmse_m)
        << "robot " << robot;
  }
}

}  // namespace
