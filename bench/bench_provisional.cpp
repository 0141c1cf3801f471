// What the tentative landmarks cost per filter step: the whole of
// scenarios/slam-hall-clutter.json (one false sighting per scan) run by one filter with the
// list on (as shipped) and off (every unpaired sighting enters the state at once). The
// simulation is made once, outside the timing; the time per iteration divided by the steps
// is the filter's cost per step, the list's bookkeeping and the state it keeps small both in
// it.
#include <benchmark/benchmark.h>

#include <string>

#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"

namespace {

void clutter_run(benchmark::State& state, const char* filter, bool tentative) {
  const slamlab::Scenario s =
      slamlab::load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/slam-hall-clutter.json");
  slamlab::SimulationOptions sim = s.sim;
  if (!tentative) sim.estimators.provisional.confirm_sightings = 1;
  const slamlab::SimulatedRun world = slamlab::simulate(sim);
  slamlab::FilterRunOptions options;
  options.problem = s.problem;
  options.filters = {filter};
  options.unscented = s.unscented;
  int steps = 0, mapped = 0;
  for (auto _ : state) {
    const slamlab::RunRecord record = slamlab::run_filters(sim, world, options);
    steps = record.step_count();
    mapped = static_cast<int>(record.filters.front().snapshots.back().landmarks.size());
    benchmark::DoNotOptimize(record.filters.data());
  }
  // Inverted rate of steps * 1e-6 per second: microseconds per step.
  state.counters["us_per_step"] = benchmark::Counter(
      1e-6 * steps, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["final_map"] = mapped;
}

void BM_EkfClutterTentative(benchmark::State& s) { clutter_run(s, "ekf", true); }
void BM_EkfClutterAtOnce(benchmark::State& s) { clutter_run(s, "ekf", false); }
void BM_UkfClutterTentative(benchmark::State& s) { clutter_run(s, "ukf", true); }
void BM_UkfClutterAtOnce(benchmark::State& s) { clutter_run(s, "ukf", false); }
void BM_FastSlam2ClutterTentative(benchmark::State& s) { clutter_run(s, "fastslam2", true); }
void BM_FastSlam2ClutterAtOnce(benchmark::State& s) { clutter_run(s, "fastslam2", false); }

BENCHMARK(BM_EkfClutterTentative)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EkfClutterAtOnce)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UkfClutterTentative)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UkfClutterAtOnce)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastSlam2ClutterTentative)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastSlam2ClutterAtOnce)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
