// Every shipped scenario, run with every estimator that solves its problem, saved as a
// slamlab log and replayed from it: the replayed record is the run's bit for bit (steps,
// truth, scans and their truth, every track with its snapshots, particles and association
// outcomes), and so are the metrics computed from it.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/estimator_registry.hpp"
#include "metrics/metrics.hpp"
#include "replay/replay.hpp"
#include "replay/slamlab_log.hpp"
#include "results/record_io.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"
#include "support/sanitizers.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace slamlab;

// What differs between a run and a replay by design: the labels of the report and the
// measured runtime. The rest of run.json is compared as text (shortest round-trip numbers).
std::string comparable_json(RunRecord r) {
  r.description.clear();
  r.parameters.clear();
  r.command_line.clear();
  for (FilterTrack& t : r.filters) t.runtime_us_per_step = 0.0;
  return record_to_json(r);
}

void expect_same_metrics(const FilterMetrics& a, const FilterMetrics& b) {
  EXPECT_EQ(a.status, b.status) << a.name;
  EXPECT_EQ(a.position_rmse_m, b.position_rmse_m) << a.name;
  EXPECT_EQ(a.heading_rmse_rad, b.heading_rmse_rad) << a.name;
  EXPECT_EQ(a.final_position_error_m, b.final_position_error_m) << a.name;
  EXPECT_EQ(a.landmark_rmse_m, b.landmark_rmse_m) << a.name;
  EXPECT_EQ(a.landmarks_mapped, b.landmarks_mapped) << a.name;
  EXPECT_EQ(a.anees, b.anees) << a.name;
  EXPECT_EQ(a.association_method, b.association_method) << a.name;
  ASSERT_EQ(a.association.has_value(), b.association.has_value()) << a.name;
  if (a.association) {
    EXPECT_EQ(a.association->sightings, b.association->sightings) << a.name;
    EXPECT_EQ(a.association->correct, b.association->correct) << a.name;
    EXPECT_EQ(a.association->wrong, b.association->wrong) << a.name;
    EXPECT_EQ(a.association->clutter_landmarks, b.association->clutter_landmarks) << a.name;
    EXPECT_EQ(a.association->spurious_landmarks, b.association->spurious_landmarks) << a.name;
  }
}

class ShippedScenarioLog : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { dir_ = slamlab::testing::fresh_test_dir("slamlab_log_replay_"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_P(ShippedScenarioLog, ReplaysEveryEstimatorBitForBit) {
  if (GetParam().rfind("seed-", 0) != 0 && GetParam() != "slam-hall-clutter.json") {
    SLAMLAB_NORMAL_BUILD_ONLY(
        "the seed scenarios and slam-hall-clutter (association, pruning, tentative landmarks) "
        "replay");
  }
  Scenario s = load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/" + GetParam());
  s.filters = estimator_names_for(s.problem);
  // The first 400 steps carry every setting the log must: the whole runs would cost minutes.
  s.sim.duration_s = std::min(s.sim.duration_s, 400 * s.sim.dt_s);
  const SimulatedRun sim = simulate(s.sim);
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = s.filters;
  options.unscented = s.unscented;
  options.snapshot_every = 10;
  RunRecord run = run_filters(s.sim, sim, options);
  run.scenario_name = s.name;

  const fs::path path = dir_ / "run.log";
  std::ofstream(path, std::ios::binary)
      << slamlab_log_text(log_from_record(run, estimator_setup(s.sim, s.problem, s.unscented)));
  const ReplayInput log = read_slamlab_log(path.string());
  const ReplayOptions replay = log_replay_options(log);
  EXPECT_EQ(replay.estimators(), s.filters);
  RunLoopOptions loop;
  loop.estimators = replay.estimators();
  loop.snapshot_every = options.snapshot_every;
  const RunRecord replayed = run_estimators(replay_inputs(log, replay), loop);

  ASSERT_EQ(replayed.filters.size(), run.filters.size());
  EXPECT_TRUE(comparable_json(replayed) == comparable_json(run))
      << "the replay of " << GetParam() << " differs from its run";
  for (std::size_t i = 0; i < run.filters.size(); ++i) {
    expect_same_metrics(compute_metrics(run, run.filters[i]),
                        compute_metrics(replayed, replayed.filters[i]));
  }
}

std::vector<std::string> shipped_scenarios() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios")) {
    if (e.path().extension() == ".json") names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ShippedScenarioLog, ::testing::ValuesIn(shipped_scenarios()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = fs::path(info.param).stem().string();
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
