// Tentative landmarks in the estimators: the delayed entry uses every sighting, the list off
// changes nothing, and on the shipped clutter scenarios the final maps hold (almost) no junk.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/ekf.hpp"
#include "core/estimator_registry.hpp"
#include "core/fastslam.hpp"
#include "core/gaussian_filter.hpp"
#include "core/motion_model.hpp"
#include "core/range_bearing.hpp"
#include "core/ukf.hpp"
#include "metrics/metrics.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"
#include "support/sanitizers.hpp"

namespace slamlab {
namespace {

// A robot that stands still and knows it (no motion noise), one landmark ahead seen every
// scan with a little noise.
EstimatorSetup standing_setup(int confirm_sightings) {
  EstimatorSetup setup;
  setup.problem = Problem::kSlam;
  setup.initial_cov = Eigen::Vector3d(1e-4, 2e-4, 1e-4).asDiagonal();
  setup.noise.sensor_cov = Eigen::Vector2d(0.01 * 0.01, 0.01 * 0.01).asDiagonal();
  setup.association.method = AssociationMethod::kNearest;
  setup.association.candidate_range_m = 7.5;
  setup.association.sensor_range_m = 5.0;
  setup.particles.count = 20;
  setup.provisional.confirm_sightings = confirm_sightings;
  setup.provisional.confirm_window_s = 1.0;
  return setup;
}

Scan standing_scan(int k) {
  return Scan{Sighting{1, 2.0 + 0.01 * std::sin(k), 0.3 + 0.005 * std::cos(k), 0}};
}

void run_standing(Estimator* e, int scans) {
  for (int k = 0; k < scans; ++k) {
    if (k > 0) {
      ASSERT_TRUE(e->predict(Control{0.0, 0.0}, 0.1));
    }
    ASSERT_TRUE(e->update(standing_scan(k)));
  }
}

// Adding the landmark at its first sighting and updating with the rest, or holding it until
// the third and applying all three then: the same estimate.
void expect_delayed_equals_immediate(const std::string& name) {
  SCOPED_TRACE(name);
  // The particles all start at the same pose, so that they stay equal and the weights the
  // early sightings would have given them change nothing.
  EstimatorSetup once = standing_setup(1), held = standing_setup(3);
  if (estimator_is_sample_based(name))
    once.initial_cov = held.initial_cov = Eigen::Matrix3d::Zero();
  const std::unique_ptr<Estimator> immediate = make_estimator(name, once);
  const std::unique_ptr<Estimator> delayed = make_estimator(name, held);
  ASSERT_TRUE(immediate && delayed);
  run_standing(delayed.get(), 2);
  EXPECT_EQ(delayed->landmark_count(), 0);
  ASSERT_EQ(delayed->provisional_landmarks().size(), 1u);
  EXPECT_EQ(delayed->last_association()[0].kind, SightingAssociation::Kind::kProvisional);
  run_standing(immediate.get(), 6);
  const std::unique_ptr<Estimator> rest = make_estimator(name, held);
  run_standing(rest.get(), 6);
  ASSERT_EQ(rest->landmark_count(), 1);
  EXPECT_TRUE(rest->provisional_landmarks().empty());
  const LandmarkEstimate a = immediate->landmarks().at(0), b = rest->landmarks().at(0);
  EXPECT_EQ(b.observations, 6);
  EXPECT_LT((a.mean_m - b.mean_m).norm(), 1e-12);
  EXPECT_LT((a.cov_m2 - b.cov_m2).norm(), 1e-12 * a.cov_m2.norm());
  EXPECT_LT((immediate->pose_mean() - rest->pose_mean()).norm(), 1e-12);
  EXPECT_LE((immediate->pose_covariance() - rest->pose_covariance()).norm(),
            1e-9 * immediate->pose_covariance().norm());
}

TEST(ProvisionalLandmarks, StandingStillDelayedEntryEqualsImmediateEntry) {
  for (const char* name : {"ekf", "ukf", "fastslam1", "fastslam2"}) {
    expect_delayed_equals_immediate(name);
  }
}

// A moving robot with a noisy motion: every estimator keeps a tentative landmark in its
// state (FastSLAM: in each particle's map) from its first sighting, so every sighting corrects
// pose and landmark at once (FastSLAM: weighs the particles, and shapes 2.0's proposal) and the
// delay loses nothing: the pose at every step is the one the list off gives, bit for bit,
// while the map shows the landmark only from its confirmation on.
TEST(ProvisionalLandmarks, TentativeSightingsCorrectThePoseAtOnce) {
  const Control u{0.5, 0.2};
  const Eigen::Vector2d landmark_m(2.0, 1.0);
  for (const char* name : {"ekf", "ukf", "fastslam1", "fastslam2"}) {
    SCOPED_TRACE(name);
    EstimatorSetup once = standing_setup(1), held = standing_setup(3);
    for (EstimatorSetup* s : {&once, &held})
      s->noise.control_cov = Eigen::Vector2d(0.02 * 0.02, 0.05 * 0.05).asDiagonal();
    const std::unique_ptr<Estimator> immediate = make_estimator(name, once);
    const std::unique_ptr<Estimator> delayed = make_estimator(name, held);
    ASSERT_TRUE(immediate && delayed);
    Pose2 truth = Pose2::Zero();
    for (int k = 0; k < 6; ++k) {
      if (k > 0) {
        ASSERT_TRUE(immediate->predict(u, 0.1));
        ASSERT_TRUE(delayed->predict(u, 0.1));
        truth = motion_step(truth, u, 0.1);
      }
      // The truth drifts from the commanded motion, so every sighting moves the pose.
      const Eigen::Vector2d z = observe_landmark(truth, landmark_m);
      const Scan scan{Sighting{1, z(0) + 0.02 * std::sin(k), z(1) + 0.01 * std::cos(k), 0}};
      ASSERT_TRUE(immediate->update(scan));
      ASSERT_TRUE(delayed->update(scan));
      EXPECT_EQ(delayed->pose_mean(), immediate->pose_mean()) << "scan " << k;
      EXPECT_EQ(delayed->pose_covariance(), immediate->pose_covariance()) << "scan " << k;
      EXPECT_EQ(delayed->last_innovation().dof(), immediate->last_innovation().dof());
      // Tentative for the first two sightings, confirmed by the third.
      EXPECT_EQ(delayed->landmark_count(), k < 2 ? 0 : 1) << "scan " << k;
      EXPECT_EQ(delayed->provisional_landmarks().size(), k < 2 ? 1u : 0u) << "scan " << k;
      EXPECT_EQ(delayed->last_association()[0].kind, k < 2 ? SightingAssociation::Kind::kProvisional
                                                     : k == 2
                                                         ? SightingAssociation::Kind::kNewLandmark
                                                         : SightingAssociation::Kind::kMatched)
          << "scan " << k;
    }
    ASSERT_EQ(delayed->landmarks().size(), 1u);
    EXPECT_EQ(delayed->landmarks()[0].mean_m, immediate->landmarks()[0].mean_m);
    EXPECT_EQ(delayed->landmarks()[0].observations, 6);
  }
}

// A false sighting seen once becomes a tentative landmark in the state; when it expires its
// rows and columns are deleted (its exact marginalization; FastSLAM: it becomes a tombstone in
// each particle's map) and the rest of the state is what it would be without that sighting
// (a landmark's first sighting tells nothing about the others).
TEST(ProvisionalLandmarks, ExpiryMarginalizesTheTentativeLandmark) {
  for (const char* name : {"ekf", "ukf", "fastslam1", "fastslam2"}) {
    SCOPED_TRACE(name);
    const std::unique_ptr<Estimator> with = make_estimator(name, standing_setup(3));
    const std::unique_ptr<Estimator> without = make_estimator(name, standing_setup(3));
    ASSERT_TRUE(with && without);
    for (int k = 0; k < 16; ++k) {
      if (k > 0) {
        ASSERT_TRUE(with->predict(Control{0.0, 0.0}, 0.1));
        ASSERT_TRUE(without->predict(Control{0.0, 0.0}, 0.1));
      }
      Scan scan = standing_scan(k);
      ASSERT_TRUE(without->update(scan));
      if (k == 4) scan.push_back(Sighting{2, 1.5, -1.2, 0});  // far from the landmark
      ASSERT_TRUE(with->update(scan));
      if (k == 4) {
        EXPECT_EQ(with->provisional_landmarks().size(), 1u);
      }
    }
    // The window (1 s, 10 scans) has closed: gone from the state, counted as expired.
    EXPECT_TRUE(with->provisional_landmarks().empty());
    EXPECT_EQ(with->landmark_count(), 1);
    if (const auto* g = dynamic_cast<const GaussianFilter*>(with.get())) {
      EXPECT_EQ(g->state().landmark_count(), 1);
      EXPECT_EQ(g->provisional_started(), 2);
      EXPECT_EQ(g->provisional_confirmed(), 1);
      EXPECT_EQ(g->provisional_expired(), 1);
    } else {
      const auto& f = dynamic_cast<const FastSlam&>(*with);
      EXPECT_EQ(f.provisional_started(), 2);
      EXPECT_EQ(f.provisional_confirmed(), 1);
      EXPECT_EQ(f.provisional_expired(), 1);
    }
    EXPECT_TRUE(with->removed_landmarks().empty());  // expired, not pruned
    const double tol = 1e-12;
    EXPECT_LT((with->pose_mean() - without->pose_mean()).norm(), tol);
    EXPECT_LT((with->pose_covariance() - without->pose_covariance()).norm(),
              tol * without->pose_covariance().norm());
    ASSERT_EQ(with->landmarks().size(), 1u);
    EXPECT_LT((with->landmarks()[0].mean_m - without->landmarks()[0].mean_m).norm(), tol);
    EXPECT_LT((with->landmarks()[0].cov_m2 - without->landmarks()[0].cov_m2).norm(),
              tol * without->landmarks()[0].cov_m2.norm());
  }
}

TEST(ProvisionalLandmarks, UnconfirmedLandmarkExpires) {
  for (const char* name : {"ekf", "ukf", "fastslam1", "fastslam2"}) {
    SCOPED_TRACE(name);
    const std::unique_ptr<Estimator> e = make_estimator(name, standing_setup(3));
    ASSERT_TRUE(e);
    run_standing(e.get(), 2);
    for (int k = 0; k < 12; ++k) {
      ASSERT_TRUE(e->predict(Control{0.0, 0.0}, 0.1));
      ASSERT_TRUE(e->update(Scan{}));
    }
    EXPECT_EQ(e->landmark_count(), 0);
    EXPECT_TRUE(e->provisional_landmarks().empty());
  }
}

// With known identities a landmark whose window closed unconfirmed starts afresh when its id
// is seen again, and then enters the map from its new sightings alone.
TEST(ProvisionalLandmarks, KnownIdentityExpiresAndStartsAfresh) {
  for (const char* name : {"ekf", "ukf", "fastslam1", "fastslam2"}) {
    SCOPED_TRACE(name);
    EstimatorSetup setup = standing_setup(3);
    setup.association.method = AssociationMethod::kKnown;
    const std::unique_ptr<Estimator> e = make_estimator(name, setup);
    ASSERT_TRUE(e);
    run_standing(e.get(), 2);
    for (int k = 0; k < 12; ++k) {
      ASSERT_TRUE(e->predict(Control{0.0, 0.0}, 0.1));
      ASSERT_TRUE(e->update(Scan{}));
    }
    EXPECT_TRUE(e->provisional_landmarks().empty());
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(e->predict(Control{0.0, 0.0}, 0.1));
      ASSERT_TRUE(e->update(standing_scan(k)));
      EXPECT_EQ(e->landmark_count(), k < 2 ? 0 : 1) << "scan " << k;
    }
    ASSERT_EQ(e->landmarks().size(), 1u);
    EXPECT_EQ(e->landmarks()[0].id, 1);
    EXPECT_EQ(e->landmarks()[0].observations, 3);
    EXPECT_TRUE(e->removed_landmarks().empty());
  }
}

// FastSLAM names a landmark started without known identities by the ordinal of its founding
// sighting over the run (what the metrics find its founder by); with known identities by the
// sensor's id.
TEST(ProvisionalLandmarks, FastSlamNamesLandmarksByTheirFoundingSightingsOrdinal) {
  for (const char* name : {"fastslam1", "fastslam2"}) {
    SCOPED_TRACE(name);
    const std::unique_ptr<Estimator> e = make_estimator(name, standing_setup(1));
    ASSERT_TRUE(e);
    EXPECT_TRUE(e->landmark_ids_are_sighting_ordinals());
    ASSERT_TRUE(e->update(Scan{Sighting{5, 2.0, 0.3, 0}, Sighting{6, 1.5, -1.2, 0}}));
    ASSERT_TRUE(e->predict(Control{0.0, 0.0}, 0.1));
    ASSERT_TRUE(e->update(Scan{Sighting{5, 2.0, 0.3, 0}, Sighting{8, 3.0, 1.4, 0}}));
    std::vector<int> ids;
    for (const LandmarkEstimate& l : e->landmarks()) ids.push_back(l.id);
    EXPECT_EQ(ids, (std::vector<int>{1, 2, 4}));
    EstimatorSetup known = standing_setup(1);
    known.association.method = AssociationMethod::kKnown;
    EXPECT_FALSE(make_estimator(name, known)->landmark_ids_are_sighting_ordinals());
  }
}

TEST(ProvisionalParams, Checks) {
  ProvisionalParams p;
  EXPECT_FALSE(p.enabled());
  std::string why;
  EXPECT_TRUE(p.is_valid(&why));
  p.confirm_sightings = 0;
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find("confirm_sightings"), std::string::npos);
  p.confirm_sightings = 3;
  EXPECT_TRUE(p.enabled());
  p.confirm_window_s = 0.0;
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find("confirm_window_s"), std::string::npos);
}

// The list off (one sighting confirms) leaves every bit as it was, whatever the window.
TEST(ProvisionalLandmarks, OffIsBitIdentical) {
  SLAMLAB_NORMAL_BUILD_ONLY("the other tentative-landmark tests run the same code");
  const Scenario s =
      load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/slam-clutter.json");
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = {"ekf", "fastslam2"};
  SimulationOptions sim = s.sim;
  sim.duration_s = 30.0;
  sim.estimators.provisional.confirm_sightings = 1;  // the shipped file has the list on
  const SimulatedRun world = simulate(sim);
  const RunRecord before = run_filters(sim, world, options);
  sim.estimators.provisional.confirm_window_s = 0.123;
  const RunRecord after = run_filters(sim, world, options);
  ASSERT_EQ(after.filters.size(), before.filters.size());
  for (std::size_t f = 0; f < before.filters.size(); ++f) {
    const FilterTrack &a = after.filters[f], &b = before.filters[f];
    SCOPED_TRACE(b.name);
    ASSERT_EQ(a.mean.size(), b.mean.size());
    for (std::size_t k = 0; k < b.mean.size(); ++k) {
      ASSERT_EQ(a.mean[k], b.mean[k]) << "step " << k;
      ASSERT_EQ(a.pose_cov[k], b.pose_cov[k]) << "step " << k;
    }
    ASSERT_EQ(a.snapshots.size(), b.snapshots.size());
    for (std::size_t s = 0; s < b.snapshots.size(); ++s) {
      ASSERT_EQ(a.snapshots[s].landmarks.size(), b.snapshots[s].landmarks.size());
      EXPECT_TRUE(a.snapshots[s].provisional.empty());
      for (std::size_t l = 0; l < b.snapshots[s].landmarks.size(); ++l) {
        EXPECT_EQ(a.snapshots[s].landmarks[l].mean_m, b.snapshots[s].landmarks[l].mean_m);
        EXPECT_EQ(a.snapshots[s].landmarks[l].cov_m2, b.snapshots[s].landmarks[l].cov_m2);
      }
    }
  }
}

// The shipped scenario with a seed and the list on or off.
struct Scored {
  std::vector<FilterMetrics> metrics;
};
Scored run_scenario(const std::string& file, std::uint64_t seed, int confirm, double window_s) {
  const Scenario s = load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/" + file);
  SimulationOptions sim = s.sim;
  sim.seed = seed;
  sim.estimators.provisional.confirm_sightings = confirm;
  sim.estimators.provisional.confirm_window_s = window_s;
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = {"ekf", "ukf", "fastslam2"};
  options.unscented = s.unscented;
  const RunRecord record = run_filters(sim, simulate(sim), options);
  Scored out;
  for (const FilterTrack& t : record.filters) out.metrics.push_back(compute_metrics(record, t));
  return out;
}

// At most 2 spurious landmarks in every final map, no real landmark lost, and the landmark
// RMSE over the seeds against the list off: the Gaussian filters no worse (0.5 % for the
// rounding of a different state dimension), FastSLAM 2.0 within `fastslam_rmse_ratio`: after
// the first expiry its run is another draw of the particle filter, which over three seeds
// can land either way (over 60 seeds the means agree within their standard error, see
// scenarios/README.md).
void expect_targets(const std::string& file, int true_landmarks, double fastslam_rmse_ratio) {
  // The settings tested are the shipped ones.
  const Scenario shipped = load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/" + file);
  EXPECT_EQ(shipped.sim.estimators.provisional.confirm_sightings, 4);
  EXPECT_EQ(shipped.sim.estimators.provisional.confirm_window_s, 1.0);
  std::vector<double> rmse_on(3, 0.0), rmse_off(3, 0.0);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(file + " seed " + std::to_string(seed));
    const Scored on = run_scenario(file, seed, 4, 1.0);
    const Scored off = run_scenario(file, seed, 1, 1.0);
    ASSERT_EQ(on.metrics.size(), 3u);
    for (std::size_t f = 0; f < on.metrics.size(); ++f) {
      const FilterMetrics& m = on.metrics[f];
      const FilterMetrics& o = off.metrics[f];
      SCOPED_TRACE(m.name);
      ASSERT_EQ(m.status, TrackStatus::kOk);
      ASSERT_TRUE(m.association && m.association->provisional);
      const AssociationOutcomes& a = *m.association;
      EXPECT_LE(a.spurious_landmarks, 2);
      // No real landmark lost: every one mapped with the list off is mapped with it on.
      EXPECT_EQ(m.landmarks_mapped, true_landmarks);
      for (std::size_t l = 0; l < o.landmarks.size(); ++l) {
        EXPECT_TRUE(!o.landmarks[l].mapped || m.landmarks[l].mapped) << o.landmarks[l].id;
      }
      // What clutter started expired in the list or is still pending, all but at most two;
      // the real landmarks entered (FastSLAM's counts follow its best particle, which may
      // change, so one may be counted short).
      const AssociationOutcomes::Provisional& h = *a.provisional;
      EXPECT_LE(h.confirmed_clutter, 2);
      EXPECT_LE(h.started_clutter - h.confirmed_clutter - h.expired_clutter, h.pending);
      EXPECT_GE(h.confirmed - h.confirmed_clutter, true_landmarks - 1);
      rmse_on[f] += *m.landmark_rmse_m;
      rmse_off[f] += *o.landmark_rmse_m;
    }
  }
  EXPECT_LE(rmse_on[0], 1.005 * rmse_off[0]) << "ekf";
  EXPECT_LE(rmse_on[1], 1.005 * rmse_off[1]) << "ukf";
  EXPECT_LE(rmse_on[2], fastslam_rmse_ratio * rmse_off[2]) << "fastslam2";
}

TEST(ShippedScenarios, SlamHallClutterTentativeLandmarksKeepTheMapClean) {
  SLAMLAB_SKIP_UNDER_SANITIZERS();
  expect_targets("slam-hall-clutter.json", 18, 1.6);
}

TEST(ShippedScenarios, SlamClutterTentativeLandmarksKeepTheMapClean) {
  SLAMLAB_SKIP_UNDER_SANITIZERS();
  expect_targets("slam-clutter.json", 6, 1.6);
}

}  // namespace
}  // namespace slamlab
