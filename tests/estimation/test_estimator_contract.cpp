// The contract every registered estimator keeps, checked for each entry of the registry and
// each problem it solves, so an estimator added to the registry is covered without a new
// test: on a short simulated run the covariance stays finite, symmetric and positive
// definite and the outputs finite; landmark_count() agrees with landmarks() and with what
// was seen; a numerical failure comes back as a failed Status, never as NaN output; the
// same seed gives bit-identical tracks; and a bad setting is refused with a reason.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/estimator.hpp"
#include "core/estimator_registry.hpp"
#include "sim/simulation.hpp"

namespace slamlab {
namespace {

struct ContractCase {
  std::string name;
  Problem problem;
};

std::vector<ContractCase> contract_cases() {
  std::vector<ContractCase> cases;
  for (const EstimatorInfo& info : estimator_registry()) {
    for (const Problem problem : info.problems) cases.push_back({info.name, problem});
  }
  return cases;
}

// A small square world: six landmarks, a 4 m loop, 80 steps.
SimulationOptions small_world() {
  SimulationOptions sim;
  sim.dt_s = 0.1;
  sim.duration_s = 8.0;
  sim.seed = 11;
  sim.landmarks = {{1, 1.0, 1.0, 0},  {2, 2.0, -0.5, 0}, {3, 0.0, 2.0, 0},
                   {4, -1.0, 0.5, 0}, {5, 1.5, 2.5, 0},  {6, -0.5, -1.0, 0}};
  sim.robot.initial_cov = Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal();
  sim.robot.speed_mps = 0.5;
  sim.robot.max_turn_rate_radps = 0.8;
  sim.robot.control_noise_cov = Eigen::Vector2d(0.02 * 0.02, 0.03 * 0.03).asDiagonal();
  sim.robot.process_noise_cov = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
  sim.sensor.max_range_m = 2.5;
  sim.sensor.noise_cov = Eigen::Vector2d(0.03 * 0.03, 0.02 * 0.02).asDiagonal();
  sim.path.waypoints_m = {{1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}, {0.0, 0.0}};
  return sim;
}

EstimatorSetup setup_for(const ContractCase& c, const SimulationOptions& sim) {
  EstimatorSetup setup;
  setup.problem = c.problem;
  setup.initial_pose = sim.robot.initial_pose;
  setup.initial_cov = sim.robot.initial_cov;
  setup.noise.control_cov = sim.robot.control_noise_cov;
  setup.noise.process_cov = sim.robot.process_noise_cov;
  setup.noise.sensor_cov = sim.sensor.noise_cov;
  if (c.problem == Problem::kLocalization) setup.known_map = sim.landmarks;
  setup.particles.count = 200;  // enough for a sample covariance of full rank, and quick
  setup.association.candidate_range_m = 1.5 * sim.sensor.max_range_m;
  setup.association.sensor_range_m = sim.sensor.max_range_m;
  return setup;
}

struct Step {
  Pose2 mean;
  Eigen::Matrix3d cov;
  int landmark_count;
};

class EstimatorContract : public ::testing::TestWithParam<ContractCase> {
 protected:
  void SetUp() override {
    sim_ = small_world();
    run_ = simulate(sim_);
    ASSERT_GT(run_.steps.size(), 50u);
  }

  std::unique_ptr<Estimator> make(std::uint64_t run_seed) const {
    const EstimatorSetup setup = setup_for_estimator(GetParam().name, setup_for(GetParam(), sim_),
                                                     AssociationMethod::kKnown, run_seed);
    std::string why;
    std::unique_ptr<Estimator> estimator = make_estimator(GetParam().name, setup, &why);
    EXPECT_NE(estimator, nullptr) << why;
    return estimator;
  }

  // Runs the whole simulation through the estimator, checking the contract at every step.
  std::vector<Step> run_checked(Estimator* estimator) const {
    std::vector<Step> track;
    std::set<int> seen;
    const bool slam = GetParam().problem == Problem::kSlam;
    for (std::size_t k = 1; k < run_.steps.size(); ++k) {
      const SimStep& s = run_.steps[k];
      const Status predicted = estimator->predict(s.command, sim_.dt_s);
      EXPECT_TRUE(predicted) << "step " << k << ": " << predicted.reason();
      const Status updated = estimator->update(s.scan);
      EXPECT_TRUE(updated) << "step " << k << ": " << updated.reason();
      for (const Sighting& o : s.scan) seen.insert(o.landmark_id);

      const Pose2 mean = estimator->pose_mean();
      const Eigen::Matrix3d P = estimator->pose_covariance();
      EXPECT_TRUE(mean.allFinite()) << "step " << k;
      EXPECT_TRUE(P.allFinite()) << "step " << k;
      EXPECT_LE((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-12 * P.cwiseAbs().maxCoeff())
          << "step " << k;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(P, Eigen::EigenvaluesOnly);
      EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << "step " << k << ":\n" << P;

      const std::vector<LandmarkEstimate> landmarks = estimator->landmarks();
      EXPECT_EQ(estimator->landmark_count(), static_cast<int>(landmarks.size())) << "step " << k;
      if (!slam) {
        EXPECT_TRUE(landmarks.empty()) << "step " << k;
      }
      for (const LandmarkEstimate& l : landmarks) {
        EXPECT_TRUE(l.mean_m.allFinite() && l.cov_m2.allFinite()) << "step " << k;
        // With known identities a mapped landmark is one that was seen.
        EXPECT_EQ(seen.count(l.id), 1u) << "landmark " << l.id << " at step " << k;
      }
      for (const PoseSample& p : estimator->pose_samples()) {
        EXPECT_TRUE(p.pose.allFinite() && std::isfinite(p.weight)) << "step " << k;
      }
      track.push_back(Step{mean, P, estimator->landmark_count()});
    }
    return track;
  }

  SimulationOptions sim_;
  SimulatedRun run_;
};

TEST_P(EstimatorContract, KeepsAFiniteSymmetricPositiveDefiniteCovarianceOnAShortRun) {
  std::unique_ptr<Estimator> estimator = make(sim_.seed);
  ASSERT_NE(estimator, nullptr);
  EXPECT_EQ(estimator->name(), GetParam().name);
  const std::vector<Step> track = run_checked(estimator.get());
  // A SLAM estimator that builds a map mapped something on a run that sees every landmark.
  if (GetParam().problem == Problem::kSlam && track.back().landmark_count > 0) {
    EXPECT_LE(track.back().landmark_count, static_cast<int>(sim_.landmarks.size()));
  }
}

TEST_P(EstimatorContract, SameSeedGivesBitIdenticalTracks) {
  std::unique_ptr<Estimator> a = make(sim_.seed);
  std::unique_ptr<Estimator> b = make(sim_.seed);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  const std::vector<Step> ta = run_checked(a.get());
  const std::vector<Step> tb = run_checked(b.get());
  ASSERT_EQ(ta.size(), tb.size());
  for (std::size_t k = 0; k < ta.size(); ++k) {
    ASSERT_TRUE(ta[k].mean == tb[k].mean) << "step " << k;
    ASSERT_TRUE(ta[k].cov == tb[k].cov) << "step " << k;
    ASSERT_EQ(ta[k].landmark_count, tb[k].landmark_count) << "step " << k;
  }
}

TEST_P(EstimatorContract, ReportsANonFiniteControlAsAFailedStatus) {
  std::unique_ptr<Estimator> estimator = make(sim_.seed);
  ASSERT_NE(estimator, nullptr);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Status s = estimator->predict(Control{nan, 0.1}, sim_.dt_s);
  EXPECT_FALSE(s);
  EXPECT_FALSE(s.reason().empty());
}

TEST_P(EstimatorContract, NeverAnswersAnAbsurdSightingWithNaN) {
  std::unique_ptr<Estimator> estimator = make(sim_.seed);
  ASSERT_NE(estimator, nullptr);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const Sighting& absurd : {Sighting{1, nan, 0.2, 0}, Sighting{2, inf, 0.1, 0}}) {
    const Status s = estimator->update(Scan{absurd});
    // Either refused, or the estimate is still a number.
    if (s) {
      EXPECT_TRUE(estimator->pose_mean().allFinite());
      EXPECT_TRUE(estimator->pose_covariance().allFinite());
      for (const LandmarkEstimate& l : estimator->landmarks()) {
        EXPECT_TRUE(l.mean_m.allFinite() && l.cov_m2.allFinite()) << "landmark " << l.id;
      }
    } else {
      EXPECT_FALSE(s.reason().empty());
    }
  }
}

TEST_P(EstimatorContract, RefusesABadSettingWithAReason) {
  const EstimatorInfo* info = find_estimator(GetParam().name);
  ASSERT_NE(info, nullptr);
  const EstimatorSetup good = setup_for(GetParam(), sim_);
  std::string why;
  EXPECT_TRUE(estimator_settings_valid(*info, good, &why)) << why;
  for (const EstimatorSetting setting : info->settings) {
    EstimatorSetup bad = good;
    switch (setting) {
      case EstimatorSetting::kUnscented:
        EXPECT_TRUE(bad.unscented.is_valid(nullptr));
        bad.unscented.alpha = 0.0;
        EXPECT_FALSE(bad.unscented.is_valid(nullptr));
        break;
      case EstimatorSetting::kParticles:
        EXPECT_TRUE(bad.particles.is_valid(nullptr));
        bad.particles.count = 0;
        EXPECT_FALSE(bad.particles.is_valid(nullptr));
        break;
      case EstimatorSetting::kAssociation:
        EXPECT_TRUE(bad.association.is_valid(nullptr));
        bad.association.pairing_gate_probability = 1.5;
        EXPECT_FALSE(bad.association.is_valid(nullptr));
        break;
      case EstimatorSetting::kInnovationGate:
        EXPECT_TRUE(bad.innovation_gate.is_valid(nullptr));
        bad.innovation_gate.probability = -0.5;
        EXPECT_FALSE(bad.innovation_gate.is_valid(nullptr));
        break;
      case EstimatorSetting::kProvisional:
        EXPECT_TRUE(bad.provisional.is_valid(nullptr));
        bad.provisional.confirm_sightings = 0;
        EXPECT_FALSE(bad.provisional.is_valid(nullptr));
        break;
      case EstimatorSetting::kGraph:
        EXPECT_TRUE(bad.graph.is_valid(nullptr));
        bad.graph.resolve_every = -1;
        EXPECT_FALSE(bad.graph.is_valid(nullptr));
        break;
    }
    why.clear();
    EXPECT_EQ(make_estimator(info->name, bad, &why), nullptr);
    EXPECT_NE(why.find(info->name), std::string::npos) << why;
    // The rule: "... must be ..." or, for the settings the readers share, "KEY: expected ...".
    EXPECT_TRUE(why.find("must be") != std::string::npos ||
                why.find(": expected ") != std::string::npos)
        << why;
  }
  // A problem it does not solve is refused the same way.
  for (const Problem other : {Problem::kLocalization, Problem::kSlam}) {
    if (info->solves(other)) continue;
    EstimatorSetup wrong = good;
    wrong.problem = other;
    why.clear();
    EXPECT_EQ(make_estimator(info->name, wrong, &why), nullptr);
    EXPECT_NE(why.find("does not solve"), std::string::npos) << why;
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, EstimatorContract, ::testing::ValuesIn(contract_cases()),
                         [](const ::testing::TestParamInfo<ContractCase>& info) {
                           return info.param.name + "_" + problem_name(info.param.problem);
                         });

TEST(EstimatorRegistry, NamesAreUniqueAndInTableOrder) {
  std::set<std::string> unique;
  std::vector<std::string> in_order;
  for (const EstimatorInfo& info : estimator_registry()) {
    EXPECT_TRUE(unique.insert(info.name).second) << info.name;
    EXPECT_FALSE(info.problems.empty()) << info.name;
    EXPECT_FALSE(info.description.empty()) << info.name;
    EXPECT_TRUE(static_cast<bool>(info.make)) << info.name;
    in_order.push_back(info.name);
  }
  EXPECT_EQ(estimator_names(), in_order);
  EXPECT_EQ(estimator_names(), (std::vector<std::string>{"ekf", "ukf", "pf", "fastslam1",
                                                         "fastslam2", "graph", "dr"}));
}

TEST(EstimatorRegistry, KnowsWhatEachEstimatorSolvesAndItsColour) {
  EXPECT_EQ(estimator_names_for(Problem::kLocalization),
            (std::vector<std::string>{"ekf", "ukf", "pf", "dr"}));
  EXPECT_EQ(estimator_names_for(Problem::kSlam),
            (std::vector<std::string>{"ekf", "ukf", "fastslam1", "fastslam2", "graph", "dr"}));
  EXPECT_TRUE(estimator_is_sample_based("pf"));
  EXPECT_TRUE(estimator_is_sample_based("fastslam2"));
  EXPECT_FALSE(estimator_is_sample_based("ekf"));
  EXPECT_FALSE(estimator_is_sample_based("no-such"));
  EXPECT_EQ(find_estimator("ekf")->colour_rgb, 0x0072B2u);
  EXPECT_EQ(find_estimator("ukf")->colour_rgb, 0xD55E00u);
  EXPECT_FALSE(find_estimator("pf")->colour_rgb.has_value());
}

TEST(EstimatorRegistry, UnknownNameGivesNullptrAndAReason) {
  std::string why;
  EXPECT_EQ(make_estimator("kf", EstimatorSetup{}, &why), nullptr);
  EXPECT_NE(why.find("unknown estimator 'kf'"), std::string::npos) << why;
  EXPECT_EQ(make_estimator("kf", EstimatorSetup{}), nullptr);
  EXPECT_EQ(find_estimator("kf"), nullptr);
}

TEST(EstimatorRegistry, RandomSeedFollowsTheNameNotThePlace) {
  EXPECT_EQ(estimator_random_seed(5, "pf"), estimator_random_seed(5, "pf"));
  EXPECT_NE(estimator_random_seed(5, "pf"), estimator_random_seed(5, "fastslam1"));
  EXPECT_NE(estimator_random_seed(5, "pf"), estimator_random_seed(6, "pf"));
  const EstimatorSetup s =
      setup_for_estimator("pf", EstimatorSetup{}, AssociationMethod::kNearest, 5);
  EXPECT_EQ(s.random_seed, estimator_random_seed(5, "pf"));
  EXPECT_EQ(s.association.method, AssociationMethod::kNearest);
  // From the run's options: the method named for the estimator, else the common one.
  EstimatorOptions options;
  options.association.method = AssociationMethod::kJcbb;
  options.association_by_filter = {{"ekf", AssociationMethod::kKnown}};
  EXPECT_EQ(setup_for_estimator("ekf", EstimatorSetup{}, options, 5).association.method,
            AssociationMethod::kKnown);
  EXPECT_EQ(setup_for_estimator("ukf", EstimatorSetup{}, options, 5).association.method,
            AssociationMethod::kJcbb);
  EXPECT_EQ(setup_for_estimator("ukf", EstimatorSetup{}, options, 5).random_seed,
            estimator_random_seed(5, "ukf"));
}

}  // namespace
}  // namespace slamlab
