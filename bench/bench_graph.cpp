// The smoother's solver on the Victoria Park graph (victoria_park.txt, GTSAM's associated
// graph: 6,969 poses, 151 landmarks): read, then solve from the chained odometry to
// convergence (Levenberg-Marquardt, sparse normal Cholesky), with and without the marginal
// covariances. bench/README.md, "Smoother".
#include <benchmark/benchmark.h>

#include <string>

#include "graph/graph_file.hpp"
#include "graph/pose_graph.hpp"

namespace {

const std::string kVictoria =
    std::string(SLAMLAB_SOURCE_DIR) + "/../shared/datasets/victoria-park/victoria_park.txt";

void solve_victoria(benchmark::State& state, bool covariances) {
  slamlab::graph::PoseGraph initial;
  std::string why;
  if (!slamlab::graph::read_graph_file(kVictoria, &initial, &why)) {
    state.SkipWithError(why.c_str());
    return;
  }
  slamlab::graph::SolveSummary s;
  for (auto _ : state) {
    slamlab::graph::PoseGraph g = initial;
    slamlab::graph::SolveOptions options;
    options.covariances = covariances;
    options.max_iterations = static_cast<int>(state.range(0));
    slamlab::graph::GraphCovariances cov;
    s = slamlab::graph::solve_graph(&g, options, &cov);
    benchmark::DoNotOptimize(g.poses.data());
  }
  state.counters["initial_cost"] = s.initial_cost;
  state.counters["final_cost"] = s.final_cost;
  state.counters["iterations"] = s.iterations;
  state.counters["converged"] = s.converged ? 1 : 0;
  state.counters["covariance_ok"] = s.covariance_ok ? 1 : 0;
}

void BM_VictoriaParkSolve(benchmark::State& state) { solve_victoria(state, false); }
void BM_VictoriaParkSolveWithCovariances(benchmark::State& state) { solve_victoria(state, true); }

void BM_VictoriaParkRead(benchmark::State& state) {
  for (auto _ : state) {
    slamlab::graph::PoseGraph g;
    std::string why;
    if (!slamlab::graph::read_graph_file(kVictoria, &g, &why)) {
      state.SkipWithError(why.c_str());
      return;
    }
    benchmark::DoNotOptimize(g.poses.data());
  }
}

}  // namespace

BENCHMARK(BM_VictoriaParkRead)->Unit(benchmark::kMillisecond)->UseRealTime();
// The argument: the iteration cap.
BENCHMARK(BM_VictoriaParkSolve)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VictoriaParkSolveWithCovariances)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_MAIN();
