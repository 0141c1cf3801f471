// Landmark existence management: removing a landmark marginalizes it out of the
// Gaussian exactly, the miss counter removes what is not seen where it should be, and on the
// shipped clutter scenario pruning leaves a map of (nearly) only real landmarks.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/ekf.hpp"
#include "core/fastslam.hpp"
#include "core/gaussian_state.hpp"
#include "core/random.hpp"
#include "core/ukf.hpp"
#include "metrics/metrics.hpp"
#include "results/record_io.hpp"
#include "results/results.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"
#include "support/random_matrices.hpp"
#include "support/sanitizers.hpp"

namespace slamlab {
namespace {

using testing::random_matrix;

Eigen::MatrixXd full_cov(const GaussianState& s) {
  Eigen::MatrixXd P(s.dim(), s.dim());
  for (int i = 0; i < s.dim(); ++i)
    for (int j = 0; j < s.dim(); ++j) P(i, j) = s.cov(i, j);
  return P;
}

// State indices that remain when the landmarks of these slots are removed.
std::vector<int> kept_indices(const GaussianState& s, const std::vector<int>& removed_slots) {
  std::vector<int> keep{0, 1, 2};
  for (int slot = 0; slot < s.landmark_count(); ++slot) {
    if (std::find(removed_slots.begin(), removed_slots.end(), slot) != removed_slots.end())
      continue;
    keep.push_back(GaussianState::index_of_slot(slot));
    keep.push_back(GaussianState::index_of_slot(slot) + 1);
  }
  return keep;
}

GaussianState random_state(int landmarks, RandomStream* rng) {
  const int n = 3 + 2 * landmarks;
  const Eigen::VectorXd x = random_matrix(n, 1, rng);
  const Eigen::MatrixXd a = random_matrix(n, n, rng);
  const Eigen::MatrixXd P = a * a.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
  std::vector<int> ids;
  for (int i = 0; i < landmarks; ++i) ids.push_back(10 * (i + 1));
  return GaussianState(x, P, ids);
}

// Expects `after` to be exactly `before` with the landmarks of removed_slots left out.
void expect_sub_state(const GaussianState& before, const std::vector<int>& removed_slots,
                      const GaussianState& after) {
  const std::vector<int> keep = kept_indices(before, removed_slots);
  const Eigen::VectorXd mean = before.mean();
  const Eigen::MatrixXd P = full_cov(before);
  ASSERT_EQ(after.dim(), static_cast<int>(keep.size()));
  ASSERT_EQ(after.landmark_count(),
            before.landmark_count() - static_cast<int>(removed_slots.size()));
  for (std::size_t r = 0; r < keep.size(); ++r) {
    EXPECT_EQ(after.mean_at(static_cast<int>(r)), mean(keep[r])) << "mean " << r;
    for (std::size_t c = 0; c < keep.size(); ++c) {
      ASSERT_EQ(after.cov(static_cast<int>(r), static_cast<int>(c)), P(keep[r], keep[c]))
          << "cov " << r << ", " << c;
    }
  }
  // The survivors keep their order and ids, and are found by id.
  int slot = 0;
  for (int old = 0; old < before.landmark_count(); ++old) {
    const int id = before.id_at(old);
    const bool gone =
        std::find(removed_slots.begin(), removed_slots.end(), old) != removed_slots.end();
    EXPECT_EQ(after.slot_of(id), gone ? -1 : slot) << "id " << id;
    if (!gone) {
      EXPECT_EQ(after.id_at(slot++), id);
    }
  }
}

TEST(LandmarkRemoval, DenseStateKeepsTheOtherSubBlocksExactly) {
  RandomStream rng(21, 1);
  const GaussianState before = random_state(8, &rng);
  GaussianState after = before;
  // The first, a middle and the last landmark; an unknown id is ignored.
  ASSERT_TRUE(after.remove_landmarks({before.id_at(0), before.id_at(4), 999, before.id_at(7)}));
  expect_sub_state(before, {0, 4, 7}, after);
  // Nothing to remove: nothing changes.
  GaussianState same = before;
  ASSERT_TRUE(same.remove_landmarks({12345}));
  expect_sub_state(before, {}, same);
}

TEST(LandmarkRemoval, CompressedStateIsFoldedThenKeepsTheSubBlocksExactly) {
  RandomStream rng(22, 1);
  GaussianState state = random_state(20, &rng);
  state.set_compression({0, 0.0, 0, 4});  // A = exactly what is sighted
  // Two updates on the landmarks of slots 0 and 1: postponed for the other 18.
  for (int k = 0; k < 2; ++k) {
    const std::vector<int> idx{0, 1, 2, 3, 4, 5, 6};
    const Eigen::MatrixXd H = random_matrix(4, 7, &rng);
    const Eigen::MatrixXd S =
        H * state.block(idx) * H.transpose() + 0.05 * Eigen::MatrixXd::Identity(4, 4);
    ASSERT_TRUE(state.update(idx, H, S, 0.1 * random_matrix(4, 1, &rng)));
  }
  ASSERT_TRUE(state.compressed());
  ASSERT_LT(state.active_dim(), state.dim());
  // The reference: the same state with its postponed updates folded in.
  GaussianState folded = state;
  ASSERT_TRUE(folded.fold_postponed());
  ASSERT_FALSE(folded.compressed());
  // One landmark of the active set and two of the postponed rest.
  const int updates_before = state.global_update_count();
  ASSERT_TRUE(state.remove_landmarks({state.id_at(1), state.id_at(9), state.id_at(19)}));
  EXPECT_FALSE(state.compressed());
  EXPECT_EQ(state.global_update_count(), updates_before + 1);
  expect_sub_state(folded, {1, 9, 19}, state);
  // And the state goes on: a landmark added and an update that compresses again.
  const Eigen::Matrix<double, 2, 3> J = random_matrix(2, 3, &rng);
  ASSERT_TRUE(
      state.add_landmark(777, Eigen::Vector2d(1, 2),
                         J * state.pose_cov() * J.transpose() + 0.01 * Eigen::Matrix2d::Identity(),
                         J, J * state.pose_cov()));
  const std::vector<int> idx{0, 1, 2, 3, 4};
  const Eigen::MatrixXd H = random_matrix(2, 5, &rng);
  const Eigen::MatrixXd S =
      H * state.block(idx) * H.transpose() + 0.05 * Eigen::MatrixXd::Identity(2, 2);
  ASSERT_TRUE(state.update(idx, H, S, 0.1 * random_matrix(2, 1, &rng)));
  EXPECT_TRUE(state.compressed());
  EXPECT_EQ(state.slot_of(777), 17);
}

// A robot standing at the origin with a real landmark ahead that every scan shows, and
// false sightings once, in the first scan: one well inside the reach, one just inside it
// (the in-view margin spares it) and one beyond it.
EstimatorSetup standing_setup(int prune_misses) {
  EstimatorSetup setup;
  setup.problem = Problem::kSlam;
  setup.initial_cov = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
  setup.noise.process_cov = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
  setup.noise.sensor_cov = Eigen::Vector2d(0.01 * 0.01, 0.01 * 0.01).asDiagonal();
  setup.association.method = AssociationMethod::kNearest;
  setup.association.candidate_range_m = 7.5;
  setup.association.sensor_range_m = 5.0;
  setup.association.prune_misses = prune_misses;
  return setup;
}

Scan standing_scan(int k) {
  // The sensor's identities, which nearest neighbour ignores.
  Scan scan{Sighting{1, 2.0, 0.0, 0}};
  if (k == 0) {
    scan.push_back(Sighting{7, 3.0, 1.5, 0});     // in view: 3 m + 2 sigma < 5 m
    scan.push_back(Sighting{8, 4.995, -1.5, 0});  // within 5 m, but not by 2 sigma
    scan.push_back(Sighting{9, 5.5, 3.0, 0});     // beyond the reach
  }
  return scan;
}

template <class Filter>
void expect_counter_removes_only_the_unseen_landmark_in_view() {
  Filter pruned(standing_setup(2)), kept(standing_setup(0));
  std::vector<int> counts;
  for (int k = 0; k < 8; ++k) {
    if (k > 0) {
      ASSERT_TRUE(pruned.predict(Control{0.0, 0.0}, 0.1));
      ASSERT_TRUE(kept.predict(Control{0.0, 0.0}, 0.1));
    }
    ASSERT_TRUE(pruned.update(standing_scan(k)));
    ASSERT_TRUE(kept.update(standing_scan(k)));
    counts.push_back(pruned.landmark_count());
  }
  // Founded by one sighting, unseen in view in scans 1, 2, 3: misses - sightings reaches 2
  // at scan 3, where it goes.
  EXPECT_EQ(counts, (std::vector<int>{4, 4, 4, 3, 3, 3, 3, 3}));
  ASSERT_EQ(pruned.removed_landmarks(), (std::vector<int>{2}));
  EXPECT_EQ(kept.landmark_count(), 4);
  EXPECT_TRUE(kept.removed_landmarks().empty());
  // Marginalizing a landmark no later sighting touches changes nothing else: the pose and
  // the other landmarks are those of the filter that kept it.
  EXPECT_LT((pruned.pose_mean() - kept.pose_mean()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((pruned.pose_covariance() - kept.pose_covariance()).cwiseAbs().maxCoeff(), 1e-15);
  const auto a = pruned.landmarks(), b = kept.landmarks();
  ASSERT_EQ(a.size(), 3u);
  const std::vector<std::size_t> kept_slot{0, 2, 3};
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[kept_slot[i]].id);
    EXPECT_LT((a[i].mean_m - b[kept_slot[i]].mean_m).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((a[i].cov_m2 - b[kept_slot[i]].cov_m2).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(LandmarkPruning, EkfCounterRemovesOnlyTheUnseenLandmarkInView) {
  expect_counter_removes_only_the_unseen_landmark_in_view<ExtendedKalmanFilter>();
}

TEST(LandmarkPruning, UkfCounterRemovesOnlyTheUnseenLandmarkInView) {
  expect_counter_removes_only_the_unseen_landmark_in_view<UnscentedKalmanFilter>();
}

// FastSLAM per particle: the same counter; the pruned landmark leaves as a tombstone that
// landmarks() and landmark_count() no longer report and association no longer offers.
void expect_fastslam_counter(FastSlam::Version version, bool full_candidate_pass) {
  EstimatorSetup setup = standing_setup(2);
  setup.particles.count = 20;
  FastSlam pruned(setup, version);
  pruned.set_full_candidate_pass(full_candidate_pass);  // the grid's candidates, or a pass
  std::vector<int> counts;
  for (int k = 0; k < 8; ++k) {
    if (k > 0) {
      ASSERT_TRUE(pruned.predict(Control{0.0, 0.0}, 0.1));
    }
    Scan scan = standing_scan(k);
    // From scan 5 a sighting where the pruned landmark was: it starts a new landmark (the
    // tombstone is no candidate) instead of reviving the old one.
    if (k == 5) scan.push_back(Sighting{10, 3.0, 1.5, 0});
    ASSERT_TRUE(pruned.update(scan));
    counts.push_back(pruned.landmark_count());
  }
  EXPECT_EQ(counts, (std::vector<int>{4, 4, 4, 3, 3, 4, 4, 4}));
  // Ids are the founding sightings' ordinals in the run: 4 in scan 0, 1 in each of 1 to 4.
  EXPECT_EQ(pruned.removed_landmarks(), (std::vector<int>{2}));
  std::vector<int> ids;
  for (const LandmarkEstimate& e : pruned.landmarks()) ids.push_back(e.id);
  EXPECT_EQ(ids, (std::vector<int>{1, 3, 4, 10}));
}

TEST(LandmarkPruning, FastSlam1CounterRemovesOnlyTheUnseenLandmarkInView) {
  expect_fastslam_counter(FastSlam::Version::k1, false);
  expect_fastslam_counter(FastSlam::Version::k1, true);
}

TEST(LandmarkPruning, FastSlam2CounterRemovesOnlyTheUnseenLandmarkInView) {
  expect_fastslam_counter(FastSlam::Version::k2, false);
  expect_fastslam_counter(FastSlam::Version::k2, true);
}

// Known identities never prune, whatever the setting.
TEST(LandmarkPruning, KnownIdentitiesIgnoreIt) {
  EstimatorSetup setup = standing_setup(1);
  setup.association.method = AssociationMethod::kKnown;
  ExtendedKalmanFilter ekf(setup);
  ASSERT_TRUE(ekf.update(Scan{{1, 2.0, 0.0, 0}, {2, 3.0, 1.5, 0}}));
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(ekf.update(Scan{{1, 2.0, 0.0, 0}}));
  EXPECT_EQ(ekf.landmark_count(), 2);
  EXPECT_TRUE(ekf.removed_landmarks().empty());
}

// scenarios/slam-clutter.json with its tentative list off (pruning alone, as
// scenarios/README.md describes it), with its pruning and with it off. The record goes
// through run.json and back first, so what is scored is what `slamlab render` would score.
std::vector<FilterMetrics> run_slam_clutter(bool prune) {
  const Scenario s =
      load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/slam-clutter.json");
  SimulationOptions sim = s.sim;
  sim.estimators.provisional.confirm_sightings = 1;
  if (!prune) sim.estimators.association.prune_misses = 0;
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = s.filters;
  options.unscented = s.unscented;
  const RunRecord ran = run_filters(sim, simulate(sim), options);
  const RunRecord record = record_from_json(record_to_json(ran), "run.json");
  std::vector<FilterMetrics> out;
  for (std::size_t f = 0; f < record.filters.size(); ++f) {
    EXPECT_EQ(record.filters[f].removed_landmarks, ran.filters[f].removed_landmarks);
    EXPECT_EQ(record.filters[f].first_seen_step.size(),
              record.filters[f].snapshots.back().landmarks.size());
    out.push_back(compute_metrics(record, record.filters[f]));
  }
  // metrics.json carries the counts (SLAM only).
  const std::string json = metrics_json(record, out);
  EXPECT_NE(
      json.find("\"landmarks_pruned\": " + std::to_string(out[0].association->landmarks_pruned)),
      std::string::npos);
  EXPECT_NE(json.find("\"spurious_landmarks\": " +
                      std::to_string(out[0].association->spurious_landmarks)),
            std::string::npos);
  return out;
}

// The counts scenarios/README.md states for slam-clutter.json, within 2 of each count and
// 10 % of each RMSE (the tolerance it states).
// The counts scenarios/README.md states for slam-clutter.json (with pruning, as shipped).
struct StatedSlamClutter {
  const char* name;
  const char* method;
  int clutter_landmarks, pruned_clutter, pruned_real, spurious, wrong;
  double landmark_rmse_m, position_rmse_m;
  bool gaussian;
};
constexpr StatedSlamClutter kStatedSlamClutter[] = {
    {"ekf", "nearest", 180, 165, 0, 15, 0, 0.0055, 0.0110, true},
    {"ukf", "jcbb", 180, 165, 0, 15, 0, 0.0057, 0.0110, true},
    {"fastslam1", "nearest", 180, 165, 0, 15, 0, 0.0118, 0.0123, false},
    {"fastslam2", "jcbb", 180, 165, 0, 15, 0, 0.0072, 0.0058, false}};
constexpr std::size_t kSlamClutterFilters = std::size(kStatedSlamClutter);

TEST(ShippedScenarios, SlamClutterPruningRemovesTheClutterLandmarks) {
  // Four filters over the whole scenario, FastSLAM with 500 particles: 81 s under ASan, 10 s
  // in the normal build; the pruning tests above run the same code under the sanitizers.
  SLAMLAB_SKIP_UNDER_SANITIZERS();
  const std::vector<FilterMetrics> on = run_slam_clutter(true);
  ASSERT_EQ(on.size(), kSlamClutterFilters);
  for (std::size_t f = 0; f < kSlamClutterFilters; ++f) {
    const StatedSlamClutter& st = kStatedSlamClutter[f];
    SCOPED_TRACE(st.name);
    const FilterMetrics& m = on[f];
    ASSERT_EQ(m.name, st.name);
    ASSERT_EQ(m.status, TrackStatus::kOk);
    ASSERT_TRUE(m.association);
    const AssociationOutcomes& a = *m.association;
    EXPECT_EQ(m.association_method, st.method);
    EXPECT_EQ(a.sightings, 807);
    EXPECT_NEAR(a.clutter_landmarks, st.clutter_landmarks, 2);
    EXPECT_NEAR(a.pruned_clutter, st.pruned_clutter, 2);
    EXPECT_NEAR(a.pruned_real(), st.pruned_real, 2);
    EXPECT_EQ(m.landmarks_mapped, 6);  // every real landmark is in the final map
    EXPECT_NEAR(a.spurious_landmarks, st.spurious, 2);
    EXPECT_NEAR(a.wrong, st.wrong, 2);
    EXPECT_NEAR(*m.landmark_rmse_m, st.landmark_rmse_m, 0.1 * st.landmark_rmse_m);
    EXPECT_NEAR(m.position_rmse_m, st.position_rmse_m, 0.1 * st.position_rmse_m);
    if (st.gaussian) {
      EXPECT_LT(*m.anees, 3.5);  // the Gaussian filters stay consistent
    }
  }
}

// A test of its own, so that ctest runs the two runs side by side.
TEST(ShippedScenarios, SlamClutterWithoutPruningKeepsTheClutterLandmarks) {
  // 500 particles each carrying 150 false landmarks: 250 s under ASan, 7 s in the normal
  // build; the sanitizer build runs the same code in the pruning tests.
  SLAMLAB_SKIP_UNDER_SANITIZERS();
  // About ten times as many false landmarks stay in the map, and real sightings get paired
  // with them: the Gaussian filters lose accuracy (FastSLAM's moves either way with the
  // random streams, and its particles pair as well as with pruning).
  const std::vector<FilterMetrics> off = run_slam_clutter(false);
  ASSERT_EQ(off.size(), kSlamClutterFilters);
  for (std::size_t f = 0; f < kSlamClutterFilters; ++f) {
    const StatedSlamClutter& st = kStatedSlamClutter[f];
    SCOPED_TRACE(st.name);
    const FilterMetrics& o = off[f];
    ASSERT_EQ(o.name, st.name);
    ASSERT_TRUE(o.association);
    EXPECT_EQ(o.association->landmarks_pruned, 0);
    EXPECT_GT(o.association->spurious_landmarks, 5 * (st.spurious + 2));
    if (st.gaussian) {
      EXPECT_GT(*o.landmark_rmse_m, 1.3 * st.landmark_rmse_m);
    }
  }
}

}  // namespace
}  // namespace slamlab
