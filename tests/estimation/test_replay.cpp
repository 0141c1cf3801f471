// Replay end to end, the recorded events through the run loop: the cut of MRCLAM dataset 6
// with a bound on the error, the innovation gate and its lock-out protection, the aligned
// map scores, the slamlab log (reader errors, and a simulated run saved and replayed bit
// for bit, particle filters included), and, when the full dataset is beside the source
// tree, all five robots against the bounds in src/replay/README.md.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/angles.hpp"
#include "metrics/alignment.hpp"
#include "record/run_loop.hpp"
#include "replay/input_error.hpp"
#include "replay/mrclam.hpp"
#include "replay/replay.hpp"
#include "replay/slamlab_log.hpp"
#include "results/replay_results.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"

namespace {

namespace fs = std::filesystem;
using namespace slamlab;

const std::string kCut = SLAMLAB_TEST_DATA_DIR "/mrclam_cut";
const std::string kFull = SLAMLAB_SOURCE_DIR "/../shared/datasets/mrclam/MRCLAM_Dataset6";

// The recorded events through the run loop, as `slamlab replay` runs them.
RunRecord replay_run(const ReplayInput& in, const ReplayOptions& options) {
  RunLoopOptions loop;
  loop.estimators = options.estimators();
  return run_estimators(replay_inputs(in, options), loop);
}

const FilterMetrics& metrics_of(const std::vector<ReplayScores>& s, const std::string& name) {
  for (const ReplayScores& x : s)
    if (x.metrics.name == name) return x.metrics;
  throw std::runtime_error("no filter " + name);
}

std::vector<ReplayScores> score_all(const RunRecord& r) {
  std::vector<ReplayScores> s;
  for (const FilterTrack& t : r.filters) s.push_back(score_replay(r, t));
  return s;
}

TEST(ReplayCut, LocalizationStaysWithinBoundAndBeatsDeadReckoning) {
  const ReplayInput in = read_mrclam(kCut, 3);
  const RunRecord r =
      replay_run(in, mrclam_replay_options(Problem::kLocalization, mrclam_noise_defaults()));
  ASSERT_EQ(r.filters.size(), 3u);  // ekf, ukf and the dead-reckoning track
  EXPECT_EQ(r.filters[2].name, "dr");
  // The cut's last command is at 80 s; it moves the robot a command delay later.
  EXPECT_NEAR(r.t_s.back(), 80.0 + mrclam_noise_defaults().calibration.command_delay_s, 0.1);
  const std::vector<ReplayScores> s = score_all(r);
  for (const char* f : {"ekf", "ukf"}) {
    EXPECT_EQ(metrics_of(s, f).status, TrackStatus::kOk);
    EXPECT_LT(metrics_of(s, f).position_rmse_m, 0.2) << f;
    EXPECT_LT(metrics_of(s, f).heading_rmse_rad, 0.15) << f;
  }
  EXPECT_GT(metrics_of(s, "dr").position_rmse_m, 2 * metrics_of(s, "ekf").position_rmse_m);
  // metrics.json has the spec's keys and the replay's.
  const std::string json = replay_metrics_json(r, s);
  for (const char* key : {"\"position_rmse_m\"", "\"anees\"", "\"landmark_rmse_aligned_m\"",
                          "\"position_rmse_aligned_m\"", "\"runtime_us_per_step\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
}

TEST(ReplayCut, SlamMapsLandmarksAndAlignsTheMap) {
  const ReplayInput in = read_mrclam(kCut, 3);
  ReplayOptions o = mrclam_replay_options(Problem::kSlam, mrclam_noise_defaults());
  const RunRecord r = replay_run(in, o);
  const ReplayScores s = score_replay(r, r.filters[0]);
  EXPECT_EQ(s.metrics.status, TrackStatus::kOk);
  EXPECT_GE(s.metrics.landmarks_mapped, 5);
  ASSERT_TRUE(s.landmark_rmse_aligned_m);
  ASSERT_TRUE(s.metrics.landmark_rmse_m);
  EXPECT_LE(*s.landmark_rmse_aligned_m, *s.metrics.landmark_rmse_m + 1e-12);
  EXPECT_LT(*s.landmark_rmse_aligned_m, 0.3);
}

// A robot standing at the origin among three known landmarks, believed at (1, 0) with a
// tiny covariance: every true innovation is far outside the gate.
ReplayInput lost_robot(int steps = 100) {
  ReplayInput in;
  in.name = "lost";
  in.landmarks = {{1, 3.0, 0.0, 0}, {2, 0.0, 3.0, 0}, {3, -3.0, 0.0, 0}};
  in.initial_pose = Pose2(1.0, 0.0, 0.0);
  for (int i = 0; i <= steps; ++i) {
    const double t = 0.1 * i;
    in.controls.push_back({t, Control{0.0, 0.0}});
    in.truth.push_back({t, Pose2::Zero()});
    if (i > 0) {
      // One landmark per scan, in turn: a scan is either accepted or rejected as a whole.
      const Landmark& l = in.landmarks[static_cast<std::size_t>(i) % in.landmarks.size()];
      in.sightings.push_back(
          {t, Sighting{l.id, std::hypot(l.x_m, l.y_m), std::atan2(l.y_m, l.x_m), 0}, {}});
    }
  }
  return in;
}

ReplayOptions lost_options(double gate, int reopen_after) {
  ReplayOptions o;
  o.filters = {"ekf", "ukf"};
  o.dead_reckoning = false;
  o.noise.sensor_cov = Eigen::Vector2d(0.01, 0.0001).asDiagonal();
  o.noise.control_cov = Eigen::Vector2d(1e-6, 1e-6).asDiagonal();
  o.noise.process_cov = Eigen::Vector3d(1e-8, 1e-8, 1e-8).asDiagonal();
  o.initial_cov = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
  o.gate_probability = gate;
  o.gate_reopen_after = reopen_after;
  return o;
}

TEST(Gate, WithoutLockOutProtectionALostFilterStaysLost) {
  const RunRecord r = replay_run(lost_robot(), lost_options(0.999, 0));
  for (const FilterTrack& t : r.filters) EXPECT_NEAR(t.mean.back()(0), 1.0, 1e-3) << t.name;
}

TEST(Gate, LockOutProtectionLetsALostFilterRecover) {
  const RunRecord r = replay_run(lost_robot(), lost_options(0.999, 5));
  for (const FilterTrack& t : r.filters) EXPECT_LT(t.mean.back().head<2>().norm(), 0.01) << t.name;
}

TEST(Gate, RejectsAnOutlierThatWouldPullTheFilter) {
  ReplayInput in = lost_robot();
  in.initial_pose = Pose2::Zero();
  in.sightings.push_back({5.05, Sighting{1, 4.5, 0.0, 0}, {}});  // 1.5 m off
  std::stable_sort(in.sightings.begin(), in.sightings.end(),
                   [](const SightingEvent& a, const SightingEvent& b) { return a.t_s < b.t_s; });
  const RunRecord gated = replay_run(in, lost_options(0.999, 5));
  const RunRecord open = replay_run(in, lost_options(0.0, 5));
  // The step of the outlier is the one at 5.05.
  const auto k = static_cast<std::size_t>(std::find(gated.t_s.begin(), gated.t_s.end(), 5.05) -
                                          gated.t_s.begin());
  ASSERT_LT(k, gated.t_s.size());
  EXPECT_LT(std::abs(gated.filters[0].mean[k](0)), 1e-6);
  EXPECT_GT(std::abs(open.filters[0].mean[k](0)), 1e-4);
}

TEST(Gate, AGateThatPassesEverythingChangesNothing) {
  ReplayInput in = lost_robot();
  in.initial_pose = Pose2(0.01, 0.0, 0.0);
  ReplayOptions wide = lost_options(1.0 - 1e-15, 5);
  wide.initial_cov = Eigen::Matrix3d::Identity() * 0.01;
  ReplayOptions off = wide;
  off.gate_probability = 0.0;
  const RunRecord a = replay_run(in, wide), b = replay_run(in, off);
  for (std::size_t f = 0; f < a.filters.size(); ++f) {
    ASSERT_EQ(a.filters[f].mean.size(), b.filters[f].mean.size());
    for (std::size_t k = 0; k < a.filters[f].mean.size(); ++k) {
      EXPECT_EQ(a.filters[f].mean[k], b.filters[f].mean[k]);
    }
  }
}

// A temporary file removed afterwards.
struct TempFile {
  explicit TempFile(const std::string& name)
      : path(fs::temp_directory_path() / ("slamlab_" + std::to_string(::getpid()) + "_" + name)) {}
  ~TempFile() { fs::remove(path); }
  void write(const std::string& text) const { std::ofstream(path, std::ios::binary) << text; }
  fs::path path;
};

TEST(SlamlabLog, ReaderErrorsNameFileAndLine) {
  TempFile f("bad.log");
  f.write("slamlab-log 1\nu 0 0.1 0\nz 0.1 1 2.0\n");
  try {
    read_slamlab_log(f.path.string());
    FAIL();
  } catch (const ReplayInputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find(f.path.string() + ":3:"), std::string::npos) << e.what();
  }
  f.write("slamlab-log 1\nu 0 0.1 0\n\n# note\nwheel 0.1 2\n");
  try {
    read_slamlab_log(f.path.string());
    FAIL();
  } catch (const ReplayInputError& e) {
    EXPECT_EQ(e.line(), 5);
  }
  f.write("u 0 0.1 0\n");
  EXPECT_THROW(read_slamlab_log(f.path.string()), ReplayInputError);
  EXPECT_THROW(read_slamlab_log((f.path.string() + ".missing")), ReplayInputError);
}

SimulationOptions small_world() {
  SimulationOptions sim;
  sim.dt_s = 0.1;
  sim.duration_s = 40.0;
  sim.seed = 7;
  sim.landmarks = {{1, 2.0, 1.0, 0}, {2, -1.0, 2.0, 0}, {3, 1.0, -2.0, 0}, {4, 3.0, 3.0, 0}};
  sim.robot.initial_cov = Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal();
  sim.robot.speed_mps = 0.3;
  sim.robot.max_turn_rate_radps = 1.0;
  sim.robot.control_noise_cov = Eigen::Vector2d(1e-4, 1e-3).asDiagonal();
  sim.robot.process_noise_cov = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
  sim.sensor.max_range_m = 3.0;
  sim.sensor.noise_cov = Eigen::Vector2d(1e-3, 1e-4).asDiagonal();
  sim.path.waypoints_m = {{2, 0}, {2, 2}, {0, 2}, {0, 0}};
  sim.path.loops = 2;
  return sim;
}

// What `run --save-log` writes and `replay log` reads: the estimates come back bit for bit.
void expect_log_round_trip(Problem problem,
                           const std::vector<std::string>& filters = {"ekf", "ukf", "dr"}) {
  const SimulationOptions sim = small_world();
  const SimulatedRun run = simulate(sim);
  FilterRunOptions fo;
  fo.problem = problem;
  fo.filters = filters;
  const RunRecord original = run_filters(sim, run, fo);
  const EstimatorSetup setup = estimator_setup(sim, problem, fo.unscented);

  TempFile f(std::string("round_trip_") + (problem == Problem::kSlam ? "slam" : "loc") +
             std::to_string(filters.size()) + ".log");
  f.write(slamlab_log_text(log_from_record(original, setup)));
  const ReplayInput log = read_slamlab_log(f.path.string());
  ReplayOptions o = log_replay_options(log);
  o.filters = fo.filters;
  const RunRecord replayed = replay_run(log, o);

  ASSERT_EQ(replayed.step_count(), original.step_count());
  for (std::size_t k = 0; k < original.t_s.size(); ++k) {
    ASSERT_EQ(replayed.t_s[k], original.t_s[k]);
    ASSERT_EQ(replayed.true_pose[k], original.true_pose[k]) << k;
  }
  ASSERT_EQ(replayed.filters.size(), original.filters.size());
  for (std::size_t i = 0; i < original.filters.size(); ++i) {
    const FilterTrack& a = original.filters[i];
    const FilterTrack& b = replayed.filters[i];
    ASSERT_EQ(a.mean.size(), b.mean.size()) << a.name;
    for (std::size_t k = 0; k < a.mean.size(); ++k) {
      ASSERT_EQ(std::memcmp(a.mean[k].data(), b.mean[k].data(), sizeof(double) * 3), 0)
          << a.name << " step " << k;
      ASSERT_EQ(std::memcmp(a.pose_cov[k].data(), b.pose_cov[k].data(), sizeof(double) * 9), 0)
          << a.name << " step " << k;
    }
    ASSERT_EQ(a.snapshots.empty(), b.snapshots.empty());
    if (!a.snapshots.empty()) {
      const auto& ma = a.snapshots.back().landmarks;
      const auto& mb = b.snapshots.back().landmarks;
      ASSERT_EQ(ma.size(), mb.size());
      for (std::size_t j = 0; j < ma.size(); ++j) {
        EXPECT_EQ(ma[j].id, mb[j].id);
        EXPECT_EQ(ma[j].mean_m, mb[j].mean_m);
      }
    }
  }
}

TEST(SlamlabLog, SimulatedLocalizationRunReplaysBitForBit) {
  expect_log_round_trip(Problem::kLocalization);
}
TEST(SlamlabLog, SimulatedSlamRunReplaysBitForBit) { expect_log_round_trip(Problem::kSlam); }

// The log carries the run's seed, and replay goes through the same run loop, so each
// particle filter draws the same random numbers as in the simulated run.
TEST(SlamlabLog, SimulatedParticleFilterRunsReplayBitForBit) {
  expect_log_round_trip(Problem::kLocalization, {"pf", "dr"});
  expect_log_round_trip(Problem::kSlam, {"fastslam1", "fastslam2", "dr"});
}

// The setups the run loop derives for a simulated run and for the replay of its log: the
// same seed per estimator name (and a different one for each name), the association's
// reach from the record's sensor reach.
TEST(RunLoop, SimulationAndReplayOfItsLogDeriveTheSameEstimatorSeeds) {
  const SimulationOptions sim = small_world();
  const SimulatedRun run = simulate(sim);
  const RunInputs simulated = simulated_inputs(sim, run, Problem::kLocalization, UnscentedParams{});
  FilterRunOptions fo;
  fo.problem = Problem::kLocalization;
  fo.filters = {};
  const RunRecord steps = run_filters(sim, run, fo);
  TempFile f("derived_setups.log");
  f.write(slamlab_log_text(log_from_record(steps, estimator_setup(sim, fo.problem, fo.unscented))));
  const ReplayInput log = read_slamlab_log(f.path.string());
  const RunInputs replayed = replay_inputs(log, log_replay_options(log));
  EXPECT_EQ(replayed.record.seed, sim.seed);
  std::vector<std::uint64_t> seeds;
  for (const char* name : {"ekf", "ukf", "pf", "fastslam1", "fastslam2", "dr"}) {
    const EstimatorSetup a = estimator_setup_for(name, simulated);
    const EstimatorSetup b = estimator_setup_for(name, replayed);
    EXPECT_EQ(a.random_seed, b.random_seed) << name;
    EXPECT_EQ(a.random_seed, estimator_random_seed(sim.seed, name)) << name;
    EXPECT_EQ(a.association.method, b.association.method) << name;
    EXPECT_EQ(a.initial_pose, b.initial_pose) << name;
    EXPECT_EQ(a.noise.sensor_cov, b.noise.sensor_cov) << name;
    EXPECT_EQ(a.association.candidate_range_m, 1.5 * sim.sensor.max_range_m) << name;
    EXPECT_EQ(b.association.candidate_range_m, 1.5 * replayed.record.sensor_max_range_m) << name;
    EXPECT_EQ(b.association.sensor_range_m, replayed.record.sensor_max_range_m) << name;
    seeds.push_back(a.random_seed);
  }
  std::sort(seeds.begin(), seeds.end());
  EXPECT_EQ(std::unique(seeds.begin(), seeds.end()), seeds.end());
}

// The whole of dataset 6, when it is there (CI has ../shared beside the clone).
class FullDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_directory(kFull)) GTEST_SKIP() << kFull << " not present";
  }
};

TEST_F(FullDataset, KnownMapLocalizationOfEveryRobot) {
  for (int robot = 1; robot <= 5; ++robot) {
    const RunRecord r =
        replay_run(read_mrclam(kFull, robot),
                   mrclam_replay_options(Problem::kLocalization, mrclam_noise_defaults()));
    const std::vector<ReplayScores> s = score_all(r);
    for (const char* f : {"ekf", "ukf"}) {
      EXPECT_EQ(metrics_of(s, f).status, TrackStatus::kOk) << "robot " << robot << " " << f;
      EXPECT_LE(metrics_of(s, f).position_rmse_m, 0.25) << "robot " << robot << " " << f;
    }
    EXPECT_GT(metrics_of(s, "dr").position_rmse_m, 1.0) << "robot " << robot;
  }
}

TEST_F(FullDataset, EkfSlamMapOfEveryRobotAfterAlignment) {
  for (int robot = 1; robot <= 5; ++robot) {
    ReplayOptions o = mrclam_replay_options(Problem::kSlam, mrclam_noise_defaults());
    o.dead_reckoning = false;
    const RunRecord r = replay_run(read_mrclam(kFull, robot), o);
    const ReplayScores s = score_replay(r, r.filters[0]);
    EXPECT_EQ(s.metrics.status, TrackStatus::kOk) << "robot " << robot;
    ASSERT_TRUE(s.landmark_rmse_aligned_m) << "robot " << robot;
    EXPECT_LE(*s.landmark_rmse_aligned_m, 0.2) << "robot " << robot;
  }
}

}  // namespace
