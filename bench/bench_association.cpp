// Data association cost: JCBB and nearest neighbour against the number of
// sightings of one scan, on a SLAM-like problem (correlated pose and landmark covariance,
// every mapped landmark near the robot a candidate, a tenth of the sightings clutter), with
// the landmarks well apart and packed close together.
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "core/angles.hpp"
#include "core/association.hpp"
#include "core/random.hpp"
#include "core/range_bearing.hpp"

namespace {

using slamlab::AssociationInput;
using slamlab::AssociationMethod;
using slamlab::AssociationParams;

// n sightings of a map of n + n/2 landmarks on a grid of the given spacing around the robot
// (so half again as many candidates as sightings); pose std 5 cm and 0.02 rad, landmark std
// 3 cm, correlated through a random factor; sensor std 2 cm and 0.01 rad.
AssociationInput make_problem(int sightings, double spacing_m, std::uint64_t seed) {
  slamlab::RandomStream rng(seed, 1);
  const int landmarks = sightings + sightings / 2;
  const int dim = 3 + 2 * landmarks;
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(landmarks))));
  Eigen::MatrixXd F(dim, dim);
  for (int r = 0; r < dim; ++r) {
    for (int c = 0; c < dim; ++c) F(r, c) = rng.normal();
  }
  Eigen::VectorXd sigma(dim);
  sigma.head<3>() << 0.05, 0.05, 0.02;
  sigma.tail(dim - 3).setConstant(0.03);
  // Correlation matrix (F F^T / dim + I) / 2, scaled to the standard deviations.
  Eigen::MatrixXd corr = (F * F.transpose() / dim + Eigen::MatrixXd::Identity(dim, dim)) / 2.0;
  const Eigen::VectorXd d = corr.diagonal().cwiseSqrt().cwiseInverse();
  corr = d.asDiagonal() * corr * d.asDiagonal();
  AssociationInput in;
  in.P = sigma.asDiagonal() * corr * sigma.asDiagonal();
  in.sensor_cov = Eigen::Vector2d(0.02 * 0.02, 0.01 * 0.01).asDiagonal();
  const slamlab::Pose2 pose(0.0, 0.0, 0.0);
  Eigen::VectorXd mean(dim);
  mean.head<3>() = pose;
  for (int j = 0; j < landmarks; ++j) {
    const double x = (j % side - 0.5 * (side - 1)) * spacing_m + 0.31;  // never at the robot
    const double y = (j / side - 0.5 * (side - 1)) * spacing_m + 0.17;
    mean.segment<2>(3 + 2 * j) = Eigen::Vector2d(x, y);
    AssociationInput::Candidate c;
    c.id = j;
    c.offset = 3 + 2 * j;
    c.z_hat = slamlab::observe_landmark(pose, mean.segment<2>(3 + 2 * j), &c.H_pose, &c.H_landmark);
    in.candidates.push_back(c);
  }
  const Eigen::MatrixXd L = in.P.llt().matrixL();
  Eigen::VectorXd e(dim);
  for (int r = 0; r < dim; ++r) e(r) = rng.normal();
  const Eigen::VectorXd truth = mean + L * e;
  for (int i = 0; i < sightings; ++i) {
    if (i % 10 == 9) {  // clutter
      in.z.emplace_back(0.5 + side * spacing_m * rng.uniform(),
                        slamlab::kPi * (2.0 * rng.uniform() - 1.0));
      continue;
    }
    const int j = (i * landmarks) / sightings;  // distinct landmarks, spread over the grid
    Eigen::Vector2d z = slamlab::observe_landmark(truth.head<3>(), truth.segment<2>(3 + 2 * j));
    z += Eigen::Vector2d(0.02 * rng.normal(), 0.01 * rng.normal());
    in.z.push_back(z);
  }
  return in;
}

void associate_scan(benchmark::State& state, AssociationMethod method, double spacing_m) {
  const int sightings = static_cast<int>(state.range(0));
  const AssociationInput in = make_problem(sightings, spacing_m, 2026);
  AssociationParams params;
  params.method = method;
  long nodes = 0;
  int paired = 0;
  for (auto _ : state) {
    const slamlab::AssociationResult r = slamlab::associate(params, in);
    benchmark::DoNotOptimize(r.candidate_of_z.data());
    nodes = r.nodes;
    paired = 0;
    for (int c : r.candidate_of_z) paired += c >= 0;
  }
  state.counters["sightings"] = sightings;
  state.counters["candidates"] = static_cast<double>(in.candidates.size());
  state.counters["paired"] = paired;
  state.counters["nodes"] = static_cast<double>(nodes);
}

void BM_JcbbSpread(benchmark::State& s) { associate_scan(s, AssociationMethod::kJcbb, 1.0); }
void BM_JcbbDense(benchmark::State& s) { associate_scan(s, AssociationMethod::kJcbb, 0.25); }
void BM_NearestSpread(benchmark::State& s) { associate_scan(s, AssociationMethod::kNearest, 1.0); }
void BM_NearestDense(benchmark::State& s) { associate_scan(s, AssociationMethod::kNearest, 0.25); }

#define SLAMLAB_SIGHTINGS Arg(2)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_JcbbSpread)->SLAMLAB_SIGHTINGS;
BENCHMARK(BM_JcbbDense)->SLAMLAB_SIGHTINGS;
BENCHMARK(BM_NearestSpread)->SLAMLAB_SIGHTINGS;
BENCHMARK(BM_NearestDense)->SLAMLAB_SIGHTINGS;

}  // namespace

BENCHMARK_MAIN();
