// The whole Victoria Park raw replay without frames, as `slamlab replay victoria DIR --no-frames
// --no-dr` runs it for EKF-SLAM (JCBB, pruning, tentative landmarks; victoria_replay_options):
// reading the files, the event grid, the filter over every step, and the GPS score. Needs the
// data set: SLAMLAB_VICTORIA_DIR, else ../shared/datasets/victoria-park beside the source.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "metrics/alignment.hpp"
#include "record/run_loop.hpp"
#include "replay/replay.hpp"
#include "replay/victoria.hpp"

namespace {

std::string dataset_dir() {
  if (const char* d = std::getenv("SLAMLAB_VICTORIA_DIR")) return d;
  return std::string(SLAMLAB_SOURCE_DIR) + "/../shared/datasets/victoria-park";
}

void BM_VictoriaEkfWholeReplay(benchmark::State& state) {
  const std::string dir = dataset_dir();
  if (!std::filesystem::is_directory(dir)) {
    state.SkipWithError(("no data set at " + dir + " (set SLAMLAB_VICTORIA_DIR)").c_str());
    return;
  }
  double rmse = 0.0;
  int mapped = 0, steps = 0;
  for (auto _ : state) {
    const slamlab::VictoriaReadOptions read;
    const slamlab::ReplayInput input = slamlab::read_victoria(dir, read);
    slamlab::ReplayOptions options = slamlab::victoria_replay_options(read);
    options.dead_reckoning = false;
    slamlab::RunLoopOptions loop;
    loop.estimators = options.estimators();
    loop.snapshot_every = 1 << 30;  // no frames: only the final map
    const slamlab::RunRecord record =
        slamlab::run_estimators(slamlab::replay_inputs(input, options), loop);
    const slamlab::ReferenceScores s = slamlab::score_against_fixes(record, record.filters.front());
    rmse = s.reference_rmse_m.value_or(-1.0);
    mapped = s.landmarks_mapped;
    steps = record.step_count();
    benchmark::DoNotOptimize(record.filters.data());
  }
  state.counters["gps_rmse_m"] = rmse;
  state.counters["mapped"] = mapped;
  state.counters["steps"] = steps;
}

BENCHMARK(BM_VictoriaEkfWholeReplay)->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3);

}  // namespace

BENCHMARK_MAIN();
