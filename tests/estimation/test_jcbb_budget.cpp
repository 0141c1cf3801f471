// JCBB's search budget running out on a whole run: the steps where it did are counted per
// estimator, carried through run.json, written in metrics.json's association outcomes, and
// the outcomes still give every sighting exactly one fate.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "metrics/metrics.hpp"
#include "results/record_io.hpp"
#include "results/results.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"

namespace slamlab {
namespace {

// close-landmarks (clusters of four posts 0.2 to 0.35 m apart, clutter) with every
// estimator pairing by JCBB under the given budget.
RunRecord close_landmarks_run(long max_nodes) {
  const Scenario s =
      load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/close-landmarks.json");
  SimulationOptions sim = s.sim;
  sim.duration_s = 60.0;  // past the first cluster
  sim.estimators.association.method = AssociationMethod::kJcbb;
  sim.estimators.association.jcbb_max_nodes = max_nodes;
  sim.estimators.association_by_filter.clear();
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = {"ekf", "pf"};
  options.unscented = s.unscented;
  return run_filters(sim, simulate(sim), options);
}

TEST(JcbbBudget, ExhaustedStepsAreCountedAndTheOutcomesStillPartitionTheSightings) {
  // Three nodes: the root, one pairing tried, one more: any scan of two or more sightings
  // with candidates runs out.
  const RunRecord record = close_landmarks_run(3);
  std::vector<FilterMetrics> metrics;
  for (const FilterTrack& t : record.filters) metrics.push_back(compute_metrics(record, t));
  const nlohmann::json written = nlohmann::json::parse(metrics_json(record, metrics));
  for (std::size_t f = 0; f < record.filters.size(); ++f) {
    const FilterTrack& track = record.filters[f];
    ASSERT_EQ(track.status, TrackStatus::kOk) << track.name;
    EXPECT_GT(track.jcbb_budget_exhausted_steps, 0) << track.name;
    EXPECT_LE(track.jcbb_budget_exhausted_steps, static_cast<int>(track.mean.size()));
    // The sightings of the steps the filter ran, and the false ones, from the record.
    int sightings = 0, clutter = 0;
    for (std::size_t k = 0; k < track.mean.size(); ++k) {
      sightings += static_cast<int>(record.scan[k].size());
      for (const SightingTruth& t : record.scan_truth[k]) clutter += t.clutter ? 1 : 0;
    }
    ASSERT_TRUE(metrics[f].association) << track.name;
    const AssociationOutcomes& o = *metrics[f].association;
    EXPECT_EQ(o.sightings, sightings) << track.name;
    EXPECT_EQ(
        o.correct + o.wrong + o.missed + o.new_landmarks + o.duplicate_landmarks + o.tentative,
        sightings - clutter)
        << track.name;
    EXPECT_EQ(o.clutter_rejected + o.clutter_matched + o.clutter_landmarks + o.clutter_tentative,
              clutter)
        << track.name;
    const nlohmann::json& a = written.at("filters").at(track.name).at("association");
    EXPECT_EQ(a.at("method"), "jcbb");
    EXPECT_EQ(a.at("jcbb_budget_exhausted_steps").get<int>(), track.jcbb_budget_exhausted_steps);
    EXPECT_EQ(a.at("sightings").get<int>(), sightings);
  }
  // run.json keeps the count, so `slamlab render` writes the same metrics.json.
  const RunRecord back = record_from_json(record_to_json(record), "run.json");
  ASSERT_EQ(back.filters.size(), record.filters.size());
  for (std::size_t f = 0; f < record.filters.size(); ++f) {
    EXPECT_EQ(back.filters[f].jcbb_budget_exhausted_steps,
              record.filters[f].jcbb_budget_exhausted_steps);
  }
}

TEST(JcbbBudget, TheDefaultBudgetIsNotReachedOnTheShippedScene) {
  // The same run under the default budget: no step runs out, and metrics.json says 0.
  const RunRecord record = close_landmarks_run(AssociationParams{}.jcbb_max_nodes);
  std::vector<FilterMetrics> metrics;
  for (const FilterTrack& t : record.filters) metrics.push_back(compute_metrics(record, t));
  const nlohmann::json written = nlohmann::json::parse(metrics_json(record, metrics));
  for (const FilterTrack& track : record.filters) {
    EXPECT_EQ(track.jcbb_budget_exhausted_steps, 0) << track.name;
    EXPECT_EQ(written.at("filters")
                  .at(track.name)
                  .at("association")
                  .at("jcbb_budget_exhausted_steps")
                  .get<int>(),
              0);
  }
  EXPECT_EQ(record_to_json(record).find("jcbb_budget_exhausted_steps"), std::string::npos);
}

}  // namespace
}  // namespace slamlab
