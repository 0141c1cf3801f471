// The persistent spatial index of FastSLAM's per-particle candidates (LandmarkGrid) against a
// brute-force reference under random inserts, moves and removes, its structural sharing, and
// FastSLAM with nearest and JCBB association giving the same bits with the index as with
// the pass over each particle's whole map it replaces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "core/angles.hpp"
#include "core/fastslam.hpp"
#include "core/landmark_grid.hpp"
#include "core/random.hpp"
#include "record/run_loop.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"
#include "support/sanitizers.hpp"

namespace slamlab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The reference: slot -> position, and the cells a query must return, by the definition
// (cell floor(p / cell) meets the square, or a coordinate is non-finite or beyond 2^30 cells),
// without the query's 1e-9 widening: the squares of the test keep off the cell borders.
using Reference = std::map<int, Eigen::Vector2d>;

bool far(const Eigen::Vector2d& p, double cell_m) {
  const Eigen::Array2d q = (p / cell_m).array().floor();
  return !((q >= -std::ldexp(1.0, 30)).all() && (q < std::ldexp(1.0, 30)).all());
}

std::vector<int> expected_query(const Reference& ref, double cell_m, const Eigen::Vector2d& c,
                                double radius_m) {
  std::vector<int> out;
  for (const auto& [slot, p] : ref) {
    bool in = far(p, cell_m);
    if (!in) {
      in = true;
      for (int k = 0; k < 2; ++k) {
        const double cell = std::floor(p(k) / cell_m);
        in = in && cell >= std::floor((c(k) - radius_m) / cell_m) &&
             cell <= std::floor((c(k) + radius_m) / cell_m);
      }
    }
    if (in) out.push_back(slot);
  }
  return out;  // std::map: ascending
}

std::vector<int> query(const LandmarkGrid& grid, const Eigen::Vector2d& c, double radius_m) {
  std::vector<int> out{-7};  // query replaces, never appends
  grid.query(c, radius_m, &out);
  return out;
}

Eigen::Vector2d random_position(RandomStream* rng) {
  if (rng->uniform() < 0.02) return {kNaN, rng->uniform()};          // a diverged mean
  if (rng->uniform() < 0.02) return {1e300, -2.0 * rng->uniform()};  // beyond 2^30 cells
  return {40.0 * rng->uniform() - 20.0, 40.0 * rng->uniform() - 20.0};
}

TEST(LandmarkGrid, QueriesMatchABruteForceReferenceThroughInsertsMovesAndRemoves) {
  RandomStream rng(11, 0);
  constexpr double kCell = 1.5;
  LandmarkGrid grid(kCell);
  Reference ref;
  std::vector<std::pair<LandmarkGrid, Reference>> old_versions;
  int next_slot = 0;
  int checked_slots = 0;
  for (int op = 0; op < 4000; ++op) {
    const double u = rng.uniform();
    if (ref.empty() || u < 0.4) {
      const Eigen::Vector2d p = random_position(&rng);
      grid.insert(next_slot, p);
      ref[next_slot++] = p;
    } else {
      auto it = ref.begin();
      std::advance(it, static_cast<long>(rng.uniform() * static_cast<double>(ref.size())));
      if (u < 0.55) {
        EXPECT_TRUE(grid.remove(it->first, it->second));
        EXPECT_FALSE(grid.remove(it->first, it->second));  // gone already
        ref.erase(it);
      } else {
        // Mostly small steps (an EKF update: usually the same cell), some jumps.
        const Eigen::Vector2d to =
            u < 0.9
                ? Eigen::Vector2d(it->second + 0.3 * Eigen::Vector2d(rng.normal(), rng.normal()))
                : random_position(&rng);
        grid.move(it->first, it->second, to);
        it->second = to;
      }
    }
    ASSERT_EQ(grid.size(), static_cast<int>(ref.size()));
    const Eigen::Vector2d c(50.0 * rng.uniform() - 25.0, 50.0 * rng.uniform() - 25.0);
    const double radius_m = (op % 3 == 0 ? 0.3 : op % 3 == 1 ? 1.0 : 2.5) * kCell;
    const std::vector<int> got = query(grid, c, radius_m);
    ASSERT_EQ(got, expected_query(ref, kCell, c, radius_m)) << "op " << op;
    for (const auto& [slot, p] : ref) {  // the superset of what a pass would keep
      if ((p - c).norm() <= radius_m || !p.allFinite()) {
        EXPECT_TRUE(std::binary_search(got.begin(), got.end(), slot));
        ++checked_slots;
      }
    }
    if (op % 400 == 0) old_versions.emplace_back(grid, ref);
  }
  EXPECT_GT(checked_slots, 1000);
  // A square wider than the occupied cells (walked instead of looked up), and a NaN center
  // or infinite radius (every slot).
  EXPECT_EQ(query(grid, {1.0, -2.0}, 1e6), expected_query(ref, kCell, {1.0, -2.0}, 1e6));
  std::vector<int> every;
  for (const auto& entry : ref) every.push_back(entry.first);
  EXPECT_EQ(query(grid, {kNaN, 0.0}, kCell), every);
  EXPECT_EQ(query(grid, {0.0, 0.0}, std::numeric_limits<double>::infinity()), every);
  // Earlier versions answer as their references did: later writes never show in them.
  for (const auto& [old_grid, old_ref] : old_versions) {
    EXPECT_EQ(old_grid.size(), static_cast<int>(old_ref.size()));
    EXPECT_EQ(query(old_grid, {3.1, 4.2}, 1.9 * kCell),
              expected_query(old_ref, kCell, {3.1, 4.2}, 1.9 * kCell));
  }
}

TEST(LandmarkGrid, CopiesShareNodesAndAWriteCopiesOnlyItsPath) {
  const std::int64_t before = LandmarkGrid::live_nodes();
  {
    LandmarkGrid grid(1.0);
    constexpr int kCells = 1024;  // a 32 x 32 block, one landmark per cell
    for (int i = 0; i < kCells; ++i) grid.insert(i, {i % 32 + 0.5, i / 32 + 0.5});
    EXPECT_EQ(grid.cell_count(), kCells);
    EXPECT_EQ(LandmarkGrid::live_nodes() - before, kCells);
    std::vector<LandmarkGrid> copies(500, grid);  // resampling: nothing copied
    EXPECT_EQ(LandmarkGrid::live_nodes() - before, kCells);
    for (std::size_t c = 0; c < copies.size(); ++c) {
      copies[c].insert(kCells + static_cast<int>(c), {c % 32 + 0.25, c / 32 % 32 + 0.25});
    }
    // One path each: the treap's depth, about 2 ln 1024 = 14 on average, far from 1024.
    const std::int64_t written = LandmarkGrid::live_nodes() - before - kCells;
    EXPECT_LT(written, 500 * 40);
    EXPECT_EQ(query(grid, {3.5, 0.5}, 0.1), std::vector<int>{3});  // the original is as it was
    EXPECT_EQ(query(copies[3], {3.5, 0.5}, 0.1), (std::vector<int>{3, kCells + 3}));
    std::cout << "[ measured ] 1024 cells: 500 copies with one insert each made " << written
              << " nodes (" << static_cast<double>(written) / 500.0 << " per write)\n";
  }
  EXPECT_EQ(LandmarkGrid::live_nodes(), before);  // all freed (no cycles)
}

TEST(LandmarkGrid, OffWithoutAPositiveFiniteCellAndRemovesOnlyWhatIsThere) {
  for (double cell_m : {0.0, -1.0, kNaN, std::numeric_limits<double>::infinity()}) {
    LandmarkGrid off(cell_m);
    off.insert(0, {0.0, 0.0});
    EXPECT_FALSE(off.enabled());
    EXPECT_EQ(off.size(), 0);
  }
  LandmarkGrid grid(2.0);
  grid.insert(5, {1.0, 1.0});
  grid.insert(5, {1.5, 1.5});  // same cell, same slot: filed once
  EXPECT_EQ(grid.size(), 1);
  EXPECT_FALSE(grid.remove(5, {3.0, 1.0}));  // another cell
  EXPECT_FALSE(grid.remove(4, {1.0, 1.0}));  // another slot
  grid.move(5, {1.0, 1.0}, {-0.5, 1.0});     // across the cell border at x = 0
  EXPECT_EQ(grid.cell_count(), 1);
  EXPECT_EQ(query(grid, {1.0, 1.0}, 0.5), std::vector<int>{});
  EXPECT_EQ(query(grid, {-1.0, 1.0}, 0.2), std::vector<int>{5});
  EXPECT_TRUE(grid.remove(5, {-0.5, 1.0}));
  EXPECT_EQ(grid.cell_count(), 0);
}

// ---------------------------------------------------------------------------------------
// FastSLAM: the same bits with the index and with the pass over the map.

FilterTrack run_fastslam(const SimulationOptions& sim, const RunRecord& steps,
                         FastSlam::Version version, AssociationMethod method, double reach_m,
                         bool full_pass) {
  EstimatorSetup setup = estimator_setup(sim, Problem::kSlam, UnscentedParams{});
  setup.particles.count = 20;
  setup.random_seed = 5;
  setup.association.method = method;
  setup.association.candidate_range_m = reach_m;
  FastSlam fs(setup, version);
  fs.set_full_candidate_pass(full_pass);
  FilterTrack track;
  track.name = fs.name();
  feed_estimator(&fs, steps, true, 1, &track);  // every step's map and particles
  return track;
}

void expect_same_bits(const FilterTrack& a, const FilterTrack& b) {
  ASSERT_EQ(a.status, TrackStatus::kOk);
  ASSERT_EQ(b.status, a.status);
  ASSERT_EQ(a.mean.size(), b.mean.size());
  for (std::size_t k = 0; k < a.mean.size(); ++k) {
    ASSERT_EQ(a.mean[k], b.mean[k]) << "step " << k;  // exact: Eigen compares every bit
    ASSERT_EQ(a.pose_cov[k], b.pose_cov[k]) << "step " << k;
  }
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t s = 0; s < a.samples.size(); ++s) {
    ASSERT_EQ(a.samples[s].samples.size(), b.samples[s].samples.size());
    for (std::size_t i = 0; i < a.samples[s].samples.size(); ++i) {
      ASSERT_EQ(a.samples[s].samples[i].pose, b.samples[s].samples[i].pose);
      ASSERT_EQ(a.samples[s].samples[i].weight, b.samples[s].samples[i].weight);
    }
  }
  ASSERT_EQ(a.snapshots.size(), b.snapshots.size());
  for (std::size_t s = 0; s < a.snapshots.size(); ++s) {
    const std::vector<LandmarkEstimate>& la = a.snapshots[s].landmarks;
    const std::vector<LandmarkEstimate>& lb = b.snapshots[s].landmarks;
    ASSERT_EQ(la.size(), lb.size()) << "snapshot " << s;
    for (std::size_t i = 0; i < la.size(); ++i) {
      ASSERT_EQ(la[i].id, lb[i].id);
      ASSERT_EQ(la[i].mean_m, lb[i].mean_m);
      ASSERT_EQ(la[i].cov_m2, lb[i].cov_m2);
      ASSERT_EQ(la[i].observations, lb[i].observations);
    }
  }
}

TEST(FastSlamLandmarkGrid, AMeanMovedIntoAnotherCellIsFoundInIt) {
  // 1 m cells. A landmark starts at (0.5, 0) from a short sighting; a long one (the range
  // noise is 0.5 m) moves its mean half way, to (1.2, 0), into the next cell; from
  // (2.1, 0) it is 0.9 m away, within reach, while the cell it started in is outside the
  // 3 x 3 cells around the pose: found only if the update refiled it.
  EstimatorSetup setup;
  setup.problem = Problem::kSlam;
  setup.noise.sensor_cov = Eigen::Vector2d(0.5 * 0.5, 0.01 * 0.01).asDiagonal();
  setup.particles.count = 1;
  setup.association.method = AssociationMethod::kNearest;
  setup.association.candidate_range_m = 1.0;
  for (FastSlam::Version version : {FastSlam::Version::k1, FastSlam::Version::k2}) {
    std::vector<std::vector<LandmarkEstimate>> maps;
    for (bool full_pass : {false, true}) {
      FastSlam fs(setup, version);
      fs.set_full_candidate_pass(full_pass);
      ASSERT_TRUE(fs.update({Sighting{7, 0.5, 0.0, 0}}));
      ASSERT_TRUE(fs.update({Sighting{7, 1.9, 0.0, 0}}));
      ASSERT_EQ(fs.last_association()[0].kind, SightingAssociation::Kind::kMatched);
      EXPECT_NEAR(fs.landmarks()[0].mean_m.x(), 1.2, 1e-12);
      ASSERT_TRUE(fs.predict(Control{2.1, 0.0}, 1.0));
      ASSERT_TRUE(fs.update({Sighting{7, 0.85, kPi, 0}}));
      EXPECT_EQ(fs.last_association()[0].kind, SightingAssociation::Kind::kMatched);
      EXPECT_EQ(fs.landmark_count(), 1);
      maps.push_back(fs.landmarks());
    }
    ASSERT_EQ(maps[0].size(), maps[1].size());
    for (std::size_t i = 0; i < maps[0].size(); ++i) {
      EXPECT_EQ(maps[0][i].mean_m, maps[1][i].mean_m);
      EXPECT_EQ(maps[0][i].cov_m2, maps[1][i].cov_m2);
    }
  }
}

TEST(FastSlamLandmarkGrid, NearestAndJcbbGiveTheSameBitsAsThePassOverTheMap) {
  SLAMLAB_NORMAL_BUILD_ONLY("the grid's own tests run the same lookups");
  // close-landmarks in SLAM: 24 landmarks 2 m apart or less on 13 x 5 m and clutter (a
  // fifth of a false sighting per scan), so the particles' maps grow by clutter landmarks
  // and the association has choices. Reaches (and cells) of 3 m (the run's 1.5 x the 2 m
  // sensor range) and 2.5 m; and with the sensor's noise five times the file's, 1 and 1.5 m,
  // where most sightings start landmarks. (These runs pass even without the refiling of
  // moved means, which matters only near the edge of the reach: the test above checks it.)
  struct Case {
    FastSlam::Version version;
    AssociationMethod method;
    double reach_m;
    double sensor_std_scale;
  };
  using V = FastSlam::Version;
  using A = AssociationMethod;
  for (const Case c : {Case{V::k2, A::kNearest, 3.0, 1.0}, Case{V::k2, A::kJcbb, 3.0, 1.0},
                       Case{V::k2, A::kNearest, 2.5, 1.0}, Case{V::k2, A::kJcbb, 2.5, 1.0},
                       Case{V::k2, A::kJcbb, 1.0, 5.0}, Case{V::k1, A::kNearest, 1.5, 5.0}}) {
    SCOPED_TRACE(std::string(association_method_name(c.method)) + " fastslam" +
                 (c.version == V::k1 ? "1" : "2") + " reach " + std::to_string(c.reach_m) +
                 " noise x" + std::to_string(c.sensor_std_scale));
    Scenario s = load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/close-landmarks.json");
    s.sim.sensor.noise_cov *= c.sensor_std_scale * c.sensor_std_scale;
    FilterRunOptions options;
    options.problem = Problem::kSlam;
    options.filters = {};
    options.snapshot_every = 1 << 30;
    const RunRecord steps = run_filters(s.sim, simulate(s.sim), options);
    const FilterTrack indexed = run_fastslam(s.sim, steps, c.version, c.method, c.reach_m, false);
    const FilterTrack full = run_fastslam(s.sim, steps, c.version, c.method, c.reach_m, true);
    expect_same_bits(indexed, full);
    // Landmarks beyond the reach at the end: the candidates were a strict subset of the map.
    const Eigen::Vector2d end_m = indexed.mean.back().head<2>();
    const auto& final_map = indexed.snapshots.back().landmarks;
    const auto beyond = std::count_if(final_map.begin(), final_map.end(), [&](const auto& l) {
      return (l.mean_m - end_m).norm() > c.reach_m;
    });
    EXPECT_GT(beyond, 0);
    std::cout << "[ measured ] " << indexed.mean.size() << " steps, " << final_map.size()
              << " landmarks mapped, " << beyond << " beyond reach at the end: identical\n";
  }
}

}  // namespace
}  // namespace slamlab
