// Particle filters: particles per second of one step (predict + update) for pf and
// fastslam2 at 100 and 1000 particles with 100 landmarks, and FastSLAM's step cost against
// the map size at a fixed particle count (the landmark tree makes it grow as log N), with
// known identities and with nearest-neighbour association (the LandmarkGrid of each particle
// against the pass over its map).
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "core/estimator.hpp"
#include "core/fastslam.hpp"
#include "core/random.hpp"
#include "core/range_bearing.hpp"

namespace {

using slamlab::Control;
using slamlab::Landmark;
using slamlab::Pose2;
using slamlab::Scan;
using slamlab::Sighting;

constexpr int kVisible = 10;  // sightings per scan
constexpr double kDt = 0.1;

// Landmarks on a square grid 1 m apart, the robot near the middle.
std::vector<Landmark> grid(int count) {
  std::vector<Landmark> out;
  const int side = static_cast<int>(std::ceil(std::sqrt(count)));
  for (int i = 0; i < count; ++i) {
    out.push_back(Landmark{i + 1, static_cast<double>(i % side) + 0.5,
                           static_cast<double>(i / side) + 0.5, 0});
  }
  return out;
}

slamlab::EstimatorSetup setup_for(slamlab::Problem problem, int particles,
                                  const std::vector<Landmark>& map) {
  slamlab::EstimatorSetup setup;
  setup.problem = problem;
  const int side = static_cast<int>(std::ceil(std::sqrt(map.size())));
  setup.initial_pose = Pose2(side / 2.0, side / 2.0, 0.0);
  setup.noise.control_cov = Eigen::Vector2d(0.005 * 0.005, 0.01 * 0.01).asDiagonal();
  setup.noise.process_cov = Eigen::Vector3d(1e-6, 1e-6, 4e-6).asDiagonal();
  setup.noise.sensor_cov = Eigen::Vector2d(1e-4, 1e-4).asDiagonal();
  if (problem == slamlab::Problem::kLocalization) setup.known_map = map;
  setup.particles.count = particles;
  setup.random_seed = 1;
  return setup;
}

// The kVisible landmarks nearest to the robot's start, seen with sensor noise.
class Scans {
 public:
  Scans(const std::vector<Landmark>& map, const Pose2& pose) : pose_(pose), rng_(2, 0) {
    std::vector<std::pair<double, int>> by_distance;
    for (std::size_t i = 0; i < map.size(); ++i) {
      by_distance.emplace_back((Eigen::Vector2d(map[i].x_m, map[i].y_m) - pose.head<2>()).norm(),
                               static_cast<int>(i));
    }
    std::sort(by_distance.begin(), by_distance.end());
    for (int k = 0; k < kVisible && k < static_cast<int>(by_distance.size()); ++k) {
      visible_.push_back(
          map[static_cast<std::size_t>(by_distance[static_cast<std::size_t>(k)].second)]);
    }
  }
  Scan next() {
    Scan scan;
    for (const Landmark& l : visible_) {
      const Eigen::Vector2d z = slamlab::observe_landmark(pose_, Eigen::Vector2d(l.x_m, l.y_m));
      scan.push_back(Sighting{l.id, z(0) + 0.01 * rng_.normal(), z(1) + 0.01 * rng_.normal(), 0});
    }
    return scan;
  }
  // Every landmark of the map, for starting them all in a SLAM filter.
  static Scan all(const std::vector<Landmark>& map, const Pose2& pose) {
    Scan scan;
    for (const Landmark& l : map) {
      const Eigen::Vector2d z = slamlab::observe_landmark(pose, Eigen::Vector2d(l.x_m, l.y_m));
      scan.push_back(Sighting{l.id, z(0), z(1), 0});
    }
    return scan;
  }

 private:
  Pose2 pose_;
  slamlab::RandomStream rng_;
  std::vector<Landmark> visible_;
};

// In SLAM maps every landmark from the start, then times steps with the kVisible nearest.
void time_steps(benchmark::State& state, slamlab::Estimator* estimator,
                const std::vector<Landmark>& map, const slamlab::EstimatorSetup& setup) {
  const int particles = setup.particles.count;
  const int landmarks = static_cast<int>(map.size());
  if (setup.problem == slamlab::Problem::kSlam &&
      !estimator->update(Scans::all(map, setup.initial_pose))) {
    state.SkipWithError("mapping");
  }
  Scans scans(map, setup.initial_pose);
  for (auto _ : state) {
    state.PauseTiming();
    const Scan scan = scans.next();
    state.ResumeTiming();
    if (!estimator->predict(Control{0.0, 0.0}, kDt)) state.SkipWithError("predict");
    if (!estimator->update(scan)) state.SkipWithError("update");
  }
  state.SetItemsProcessed(state.iterations() * particles);  // items/s: particles per second
  state.counters["particles"] = particles;
  state.counters["landmarks"] = landmarks;
  state.counters["mapped"] = estimator->landmark_count();
}

void particle_step(benchmark::State& state, const char* filter, slamlab::Problem problem,
                   int particles, int landmarks) {
  const std::vector<Landmark> map = grid(landmarks);
  const slamlab::EstimatorSetup setup = setup_for(problem, particles, map);
  time_steps(state, slamlab::make_estimator(filter, setup).get(), map, setup);
}

void BM_PfStep(benchmark::State& s) {
  particle_step(s, "pf", slamlab::Problem::kLocalization, static_cast<int>(s.range(0)), 100);
}
void BM_FastSlam2Step(benchmark::State& s) {
  particle_step(s, "fastslam2", slamlab::Problem::kSlam, static_cast<int>(s.range(0)), 100);
}
void BM_FastSlam1Step(benchmark::State& s) {
  particle_step(s, "fastslam1", slamlab::Problem::kSlam, static_cast<int>(s.range(0)), 100);
}
// Fixed particles, growing map: the same kVisible sightings per step.
constexpr int kMapSweepParticles = 20;
void BM_FastSlam2StepVsMap(benchmark::State& s) {
  particle_step(s, "fastslam2", slamlab::Problem::kSlam, kMapSweepParticles,
                static_cast<int>(s.range(0)));
}

// The same with per-particle nearest-neighbour association: the candidates are the
// landmarks within 3 m (1.5 x the reach of the 10 sightings, about 28 landmarks), found in
// each particle's LandmarkGrid (second argument 0) or by the pass over its whole map that
// the grid replaced (1).
void BM_FastSlam2NearestStepVsMap(benchmark::State& s) {
  const std::vector<Landmark> map = grid(static_cast<int>(s.range(0)));
  slamlab::EstimatorSetup setup = setup_for(slamlab::Problem::kSlam, kMapSweepParticles, map);
  setup.association.method = slamlab::AssociationMethod::kNearest;
  setup.association.candidate_range_m = 3.0;
  slamlab::FastSlam estimator(setup, slamlab::FastSlam::Version::k2);
  estimator.set_full_candidate_pass(s.range(1) != 0);
  time_steps(s, &estimator, map, setup);
  s.counters["full_pass"] = static_cast<double>(s.range(1));
}

BENCHMARK(BM_PfStep)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FastSlam2Step)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FastSlam1Step)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FastSlam2StepVsMap)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FastSlam2NearestStepVsMap)
    ->ArgsProduct({{100, 1000, 10000}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
