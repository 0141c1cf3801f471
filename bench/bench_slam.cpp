// EKF- and UKF-SLAM cost against the map size, beside the cost of one read-and-write pass
// over a covariance matrix of the same size (the yardstick of the O(n^2) update budget).
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cstdint>

#include "sim/slam_workload.hpp"

namespace {

constexpr int kVisible = 15;

// One pass that reads and writes every entry of the full dim x dim covariance.
void BM_CovariancePass(benchmark::State& state) {
  const int dim = 3 + 2 * static_cast<int>(state.range(0));
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(dim, dim);
  for (auto _ : state) {
    P.array() *= 1.0000001;
    benchmark::DoNotOptimize(P.data());
    benchmark::ClobberMemory();
  }
  state.counters["dim"] = dim;
}

// The dense update's floor: one batched rank-30 update (15 sightings, 2 rows each) of the
// lower triangle by Eigen's symmetric rank-k kernel, on one thread. GaussianState's dense
// downdate is this call (two threads from 600 states on).
void BM_RankUpdateFloor(benchmark::State& state) {
  const int dim = 3 + 2 * static_cast<int>(state.range(0));
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(dim, dim);
  // Small entries: the downdates of all iterations keep P well away from overflow.
  const Eigen::MatrixXd W = 1e-6 * Eigen::MatrixXd::Random(dim, 2 * kVisible);
  for (auto _ : state) {
    P.selfadjointView<Eigen::Lower>().rankUpdate(W, -1.0);
    benchmark::DoNotOptimize(P.data());
    benchmark::ClobberMemory();
  }
  state.counters["dim"] = dim;
}

// One SLAM step: predict, then the update with kVisible sightings of mapped landmarks.
// The time per iteration is the mean over many steps, so the compressed filter's occasional
// global updates are in it, amortized.
void slam_step(benchmark::State& state, const char* filter_name, bool predict, bool update,
               bool dense = false) {
  const int landmarks = static_cast<int>(state.range(0));
  slamlab::SlamWorkload workload(landmarks, std::min(kVisible, landmarks));
  auto filter = workload.make_mapped_filter(filter_name);
  if (dense) filter->set_compression({1 << 30, 1.5, 40, 100});
  const int global_before = filter->state().global_update_count();
  std::int64_t steps = 0;
  double slowest_us = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    const slamlab::SlamWorkload::Step step = workload.next_step();
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    if (predict && !filter->predict(step.command, workload.dt_s())) state.SkipWithError("predict");
    if (!predict) {
      state.PauseTiming();
      (void)filter->predict(step.command, workload.dt_s());
      state.ResumeTiming();
    }
    if (update && !filter->update(step.scan)) state.SkipWithError("update");
    slowest_us = std::max(
        slowest_us,
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    ++steps;
  }
  // The slowest step (wall, its paused parts included when predict or update is left out):
  // the mean hides a stall.
  state.counters["slowest_step_us"] = slowest_us;
  state.counters["landmarks"] = landmarks;
  state.counters["global_updates_per_1000_steps"] =
      1000.0 * (filter->state().global_update_count() - global_before) /
      static_cast<double>(std::max<std::int64_t>(1, steps));
}

void BM_EkfStep(benchmark::State& s) { slam_step(s, "ekf", true, true); }
void BM_EkfPredict(benchmark::State& s) { slam_step(s, "ekf", true, false); }
void BM_EkfUpdate(benchmark::State& s) { slam_step(s, "ekf", false, true); }
void BM_EkfStepDense(benchmark::State& s) { slam_step(s, "ekf", true, true, true); }
void BM_UkfStep(benchmark::State& s) { slam_step(s, "ukf", true, true); }
void BM_UkfPredict(benchmark::State& s) { slam_step(s, "ukf", true, false); }
void BM_UkfUpdate(benchmark::State& s) { slam_step(s, "ukf", false, true); }
void BM_UkfStepDense(benchmark::State& s) { slam_step(s, "ukf", true, true, true); }

#define SLAMLAB_MAP_SIZES \
  Arg(10)->Arg(100)->Arg(200)->Arg(500)->Arg(1000)->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_CovariancePass)->SLAMLAB_MAP_SIZES;
BENCHMARK(BM_RankUpdateFloor)->SLAMLAB_MAP_SIZES;
BENCHMARK(BM_EkfStep)->SLAMLAB_MAP_SIZES;
BENCHMARK(BM_EkfPredict)->SLAMLAB_MAP_SIZES;
BENCHMARK(BM_EkfUpdate)->SLAMLAB_MAP_SIZES;
BENCHMARK(BM_EkfStepDense)->SLAMLAB_MAP_SIZES;
BENCHMARK(BM_UkfStep)->SLAMLAB_MAP_SIZES;
BENCHMARK(BM_UkfPredict)->SLAMLAB_MAP_SIZES;
BENCHMARK(BM_UkfUpdate)->SLAMLAB_MAP_SIZES;
BENCHMARK(BM_UkfStepDense)->SLAMLAB_MAP_SIZES;
// The drive of the no-stall target: 5,000 steps at 1000 landmarks, mean and slowest step.
BENCHMARK(BM_EkfStep)
    ->Name("BM_EkfStepDrive5000")
    ->Arg(1000)
    ->Iterations(5000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_UkfStep)
    ->Name("BM_UkfStepDrive5000")
    ->Arg(1000)
    ->Iterations(5000)
    ->Unit(benchmark::kMicrosecond);
// The dense steps again with the CPU of all the process's threads (the downdate runs on two
// from 600 states on), to set beside BM_RankUpdateFloor's one thread on a loaded machine.
BENCHMARK(BM_EkfStepDense)
    ->Name("BM_EkfStepDenseProcessCpu")
    ->Arg(200)
    ->Arg(1000)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_UkfStepDense)
    ->Name("BM_UkfStepDenseProcessCpu")
    ->Arg(200)
    ->Arg(1000)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  // As slamlab's main() does (src/app/main.cpp): freed temporaries stay with the process.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
