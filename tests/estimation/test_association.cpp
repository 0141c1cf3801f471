// Data association: the chi-square gates, nearest neighbour, JCBB against an
// exhaustive search of every hypothesis, a hand-made scene where nearest neighbour pairs
// wrongly and JCBB does not, agreement when landmarks are far apart, and signatures; the
// simulated sensor failures (missed detections, misidentification, clutter) and their truth.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <vector>

#include "core/angles.hpp"
#include "core/association.hpp"
#include "core/random.hpp"
#include "core/range_bearing.hpp"
#include "core/unscented.hpp"
#include "metrics/chi_square.hpp"
#include "metrics/metrics.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"
#include "support/random_matrices.hpp"

namespace slamlab {
namespace {

using Candidate = AssociationInput::Candidate;

AssociationParams params_for(AssociationMethod method) {
  AssociationParams p;
  p.method = method;
  return p;
}

// A candidate predicted from `pose` for a landmark at `position`; offset -1 for a known-map
// landmark, else its row in P.
Candidate candidate(int id, const Pose2& pose, const Eigen::Vector2d& position, int offset,
                    int signature = 0) {
  Candidate c;
  c.id = id;
  c.signature = signature;
  c.offset = offset;
  c.z_hat = observe_landmark(pose, position, &c.H_pose, &c.H_landmark);
  if (offset < 0) c.H_landmark.setZero();
  return c;
}

// The joint NIS of a hypothesis formed the slow way: the stacked H over the whole P, the
// full S = H P H^T + Q, one solve. Infinity when S is not positive definite.
double joint_nis_direct(const AssociationInput& in, const std::vector<int>& candidate_of_z) {
  std::vector<int> zs;
  for (std::size_t i = 0; i < candidate_of_z.size(); ++i) {
    if (candidate_of_z[i] >= 0) zs.push_back(static_cast<int>(i));
  }
  const auto m = static_cast<Eigen::Index>(2 * zs.size());
  if (m == 0) return 0.0;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, in.P.rows());
  Eigen::VectorXd nu(m);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(m, m);
  for (std::size_t a = 0; a < zs.size(); ++a) {
    const Candidate& c = in.candidates[static_cast<std::size_t>(candidate_of_z[zs[a]])];
    const auto r = static_cast<Eigen::Index>(2 * a);
    H.block<2, 3>(r, 0) = c.H_pose;
    if (c.offset >= 0) H.block<2, 2>(r, c.offset) = c.H_landmark;
    const Eigen::Vector2d& z = in.z[static_cast<std::size_t>(zs[a])];
    nu(r) = z(0) - c.z_hat(0);
    nu(r + 1) = angle_diff(z(1), c.z_hat(1));
    Q.block<2, 2>(r, r) = in.sensor_cov;
  }
  const Eigen::MatrixXd S = H * in.P * H.transpose() + Q;
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return nu.dot(llt.solve(nu));
}

// Every injective partial hypothesis whose pairings are each individually compatible and
// jointly compatible: the most pairings, then the smallest joint NIS.
struct Exhaustive {
  int pairings = 0;
  double nis = 0.0;
};
Exhaustive exhaustive_best(const AssociationParams& params, const AssociationInput& in) {
  const int n = static_cast<int>(in.z.size());
  const int m = static_cast<int>(in.candidates.size());
  const double gate = chi_square_quantile(params.pairing_gate_probability, 2);
  Exhaustive best;
  std::vector<int> h(static_cast<std::size_t>(n), -1);
  std::vector<bool> used(static_cast<std::size_t>(m), false);
  std::function<void(int, int)> visit = [&](int i, int k) {
    if (i == n) {
      if (k == 0) return;
      const double nis = joint_nis_direct(in, h);
      if (nis > chi_square_quantile(params.pairing_gate_probability, 2.0 * k)) return;
      if (k > best.pairings || (k == best.pairings && nis < best.nis)) best = {k, nis};
      return;
    }
    visit(i + 1, k);
    for (int j = 0; j < m; ++j) {
      if (used[static_cast<std::size_t>(j)]) continue;
      std::vector<int> single(static_cast<std::size_t>(n), -1);
      single[static_cast<std::size_t>(i)] = j;
      if (joint_nis_direct(in, single) > gate) continue;
      used[static_cast<std::size_t>(j)] = true;
      h[static_cast<std::size_t>(i)] = j;
      visit(i + 1, k + 1);
      h[static_cast<std::size_t>(i)] = -1;
      used[static_cast<std::size_t>(j)] = false;
    }
  };
  visit(0, 0);
  return best;
}

int pairings_of(const AssociationResult& r) {
  return static_cast<int>(std::count_if(r.candidate_of_z.begin(), r.candidate_of_z.end(),
                                        [](int c) { return c >= 0; }));
}

TEST(ChiSquareEvenDof, MatchesTheGeneralQuantile) {
  for (int dof : {2, 4, 6, 10, 40, 200}) {
    for (double p : {0.5, 0.9, 0.95, 0.99, 0.9999}) {
      SCOPED_TRACE(::testing::Message() << "dof " << dof << ", p " << p);
      const double expected = chi_square_quantile(p, dof);
      EXPECT_NEAR(chi_square_quantile_even_dof(dof, p), expected, 1e-9 * expected);
    }
  }
  // Two degrees of freedom in closed form, -2 ln(1 - p), and a table value.
  EXPECT_NEAR(chi_square_quantile_even_dof(2, 0.99), -2.0 * std::log(0.01), 1e-10);
  EXPECT_NEAR(chi_square_quantile_even_dof(4, 0.95), 9.487729, 1e-6);
  EXPECT_THROW(chi_square_quantile_even_dof(3, 0.9), std::invalid_argument);
}

TEST(Association, KnownIsLeftToTheCaller) {
  AssociationInput in;
  in.z = {Eigen::Vector2d(1.0, 0.0)};
  in.candidates = {candidate(1, Pose2::Zero(), Eigen::Vector2d(1.0, 0.0), -1)};
  in.sensor_cov = Eigen::Matrix2d::Identity() * 1e-4;
  const AssociationResult r = associate(params_for(AssociationMethod::kKnown), in);
  EXPECT_EQ(r.candidate_of_z, std::vector<int>{-1});
  EXPECT_EQ(r.starts_landmark, std::vector<bool>{false});
}

// One landmark at 2 m; a sighting on it pairs, one between the two gates is left out, one
// far outside both starts a landmark.
TEST(Association, TheTwoGatesSeparatePairNeitherAndNew) {
  const Pose2 pose = Pose2::Zero();
  AssociationInput in;
  in.sensor_cov = Eigen::Vector2d(0.01 * 0.01, 0.01 * 0.01).asDiagonal();
  in.candidates = {candidate(7, pose, Eigen::Vector2d(2.0, 0.0), -1)};
  const double sigma = 0.01;  // S = Q: the pose and the landmark are exact
  // Squared distances 1, 9.21 + 1 (between chi2(2, .99) = 9.21 and chi2(2, .9999) = 18.4),
  // and 100.
  in.z = {Eigen::Vector2d(2.0 + sigma, 0.0), Eigen::Vector2d(2.0 + std::sqrt(10.21) * sigma, 0.0),
          Eigen::Vector2d(2.0, 10.0 * sigma)};
  for (AssociationMethod method : {AssociationMethod::kNearest, AssociationMethod::kJcbb}) {
    SCOPED_TRACE(association_method_name(method));
    const AssociationResult r = associate(params_for(method), in);
    EXPECT_EQ(r.candidate_of_z, (std::vector<int>{0, -1, -1}));
    EXPECT_EQ(r.starts_landmark, (std::vector<bool>{false, false, true}));
    EXPECT_NEAR(r.nearest_d2[0], 1.0, 1e-9);
    EXPECT_NEAR(r.nearest_d2[2], 100.0, 1e-6);
  }
}

TEST(Association, NearestNeighbourNeverUsesACandidateTwice) {
  const Pose2 pose = Pose2::Zero();
  AssociationInput in;
  in.sensor_cov = Eigen::Vector2d(0.05 * 0.05, 0.05 * 0.05).asDiagonal();
  in.candidates = {candidate(1, pose, Eigen::Vector2d(2.0, 0.0), -1),
                   candidate(2, pose, Eigen::Vector2d(2.0, 0.2), -1)};
  // Both sightings are nearest to landmark 1; the closer keeps it, the other gets 2.
  in.z = {Eigen::Vector2d(2.0, 0.03), Eigen::Vector2d(2.0, 0.01)};
  const AssociationResult r = associate(params_for(AssociationMethod::kNearest), in);
  EXPECT_EQ(r.candidate_of_z, (std::vector<int>{1, 0}));
}

TEST(Association, SignaturesNarrowTheCandidates) {
  const Pose2 pose = Pose2::Zero();
  AssociationInput in;
  in.sensor_cov = Eigen::Vector2d(0.05 * 0.05, 0.05 * 0.05).asDiagonal();
  in.candidates = {candidate(1, pose, Eigen::Vector2d(2.0, 0.0), -1, /*signature=*/1),
                   candidate(2, pose, Eigen::Vector2d(2.0, 0.1), -1, /*signature=*/2)};
  in.z = {Eigen::Vector2d(2.0, 0.01)};  // nearest to 1, but of class 2
  in.z_signature = {2};
  for (AssociationMethod method : {AssociationMethod::kNearest, AssociationMethod::kJcbb}) {
    SCOPED_TRACE(association_method_name(method));
    AssociationParams p = params_for(method);
    EXPECT_EQ(associate(p, in).candidate_of_z, std::vector<int>{1});
    p.use_signature = false;
    EXPECT_EQ(associate(p, in).candidate_of_z, std::vector<int>{0});
    // Unknown classes match anything.
    p.use_signature = true;
    AssociationInput unknown = in;
    unknown.z_signature = {0};
    EXPECT_EQ(associate(p, unknown).candidate_of_z, std::vector<int>{0});
  }
}

// The lab exercise's warning made concrete: two landmarks 3 m ahead, 0.6 m apart across the path,
// and a robot whose lateral position is uncertain (0.3 m) and 0.4 m off. Each sighting alone fits
// more than one landmark; nearest neighbour gives the first sighting to the wrong one and
// then has nothing left for the second, JCBB pairs both through the common pose error.
TEST(Association, JcbbPairsWhereNearestNeighbourFails) {
  const Pose2 estimate = Pose2::Zero();
  const Pose2 truth(0.0, -0.4, 0.0);
  const Eigen::Vector2d a(3.0, -0.3), b(3.0, 0.3);
  AssociationInput in;
  in.sensor_cov = Eigen::Vector2d(0.01 * 0.01, 0.01 * 0.01).asDiagonal();
  in.P = Eigen::Vector3d(0.01 * 0.01, 0.3 * 0.3, 0.001 * 0.001).asDiagonal();
  in.candidates = {candidate(1, estimate, a, -1), candidate(2, estimate, b, -1)};
  in.z = {observe_landmark(truth, a), observe_landmark(truth, b)};

  const AssociationResult nn = associate(params_for(AssociationMethod::kNearest), in);
  EXPECT_EQ(nn.candidate_of_z, (std::vector<int>{1, -1}));  // sighting of a taken as b

  const AssociationResult jcbb = associate(params_for(AssociationMethod::kJcbb), in);
  EXPECT_EQ(jcbb.candidate_of_z, (std::vector<int>{0, 1}));
  EXPECT_NEAR(jcbb.joint_nis, joint_nis_direct(in, jcbb.candidate_of_z), 1e-9);
  EXPECT_EQ(jcbb.starts_landmark, (std::vector<bool>{false, false}));
}

// Random small SLAM problems (correlated landmark and pose covariance, clutter, landmarks
// close together): JCBB finds as many pairings as an exhaustive search of every injective
// hypothesis, with the same smallest joint NIS, and its own NIS is the direct one.
TEST(Association, JcbbFindsTheLargestJointlyCompatibleHypothesis) {
  RandomStream rng(2026, 6);
  const AssociationParams params = params_for(AssociationMethod::kJcbb);
  int with_pairings = 0, nn_fewer = 0;
  for (int trial = 0; trial < 300; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    const int m = 1 + static_cast<int>(rng.uniform() * 5);  // landmarks
    const int n = 1 + static_cast<int>(rng.uniform() * 5);  // sightings
    const int dim = 3 + 2 * m;
    const Eigen::MatrixXd A = testing::random_matrix(dim, dim, &rng);
    Eigen::MatrixXd P =
        0.02 * (A * A.transpose()) / dim + 1e-4 * Eigen::MatrixXd::Identity(dim, dim);
    P.block<3, 3>(0, 0) += Eigen::Vector3d(0.02, 0.02, 0.002).asDiagonal();
    Eigen::VectorXd mean(dim);
    mean.head<3>() = Pose2(0.0, 0.0, 0.0);
    for (int j = 0; j < m; ++j) {  // landmarks 1.5 to 3 m ahead, 0.5 m apart across
      mean.segment<2>(3 + 2 * j) =
          Eigen::Vector2d(1.5 + 1.5 * rng.uniform(), 0.5 * (j - 2) + 0.1 * rng.normal());
    }
    AssociationInput in;
    in.P = P;
    in.sensor_cov = Eigen::Vector2d(0.02 * 0.02, 0.02 * 0.02).asDiagonal();
    for (int j = 0; j < m; ++j) {
      in.candidates.push_back(candidate(j, mean.head<3>(), mean.segment<2>(3 + 2 * j), 3 + 2 * j));
    }
    // The true state drawn from P; sightings of a random subset of landmarks, and clutter.
    const Eigen::MatrixXd L = P.llt().matrixL();
    Eigen::VectorXd e(dim);
    for (int r = 0; r < dim; ++r) e(r) = rng.normal();
    const Eigen::VectorXd truth = mean + L * e;
    for (int i = 0; i < n; ++i) {
      if (rng.uniform() < 0.25) {
        in.z.emplace_back(1.0 + 2.0 * rng.uniform(), 1.2 * (rng.uniform() - 0.5));
      } else {
        const int j = static_cast<int>(rng.uniform() * m);
        Eigen::Vector2d z = observe_landmark(truth.head<3>(), truth.segment<2>(3 + 2 * j));
        // Draws named, so every compiler takes them in one order (argument order is unspecified).
        const double bearing_noise = 0.02 * rng.normal();
        const double range_noise = 0.02 * rng.normal();
        z += Eigen::Vector2d(range_noise, bearing_noise);
        in.z.push_back(z);
      }
    }
    const AssociationResult r = associate(params, in);
    const Exhaustive best = exhaustive_best(params, in);
    ASSERT_EQ(pairings_of(r), best.pairings);
    if (best.pairings > 0) {
      ++with_pairings;
      EXPECT_NEAR(r.joint_nis, best.nis, 1e-7 * (1.0 + best.nis));
      EXPECT_NEAR(r.joint_nis, joint_nis_direct(in, r.candidate_of_z), 1e-7 * (1.0 + best.nis));
    }
    // No candidate twice.
    std::vector<int> used;
    for (int c : r.candidate_of_z) {
      if (c >= 0) used.push_back(c);
    }
    std::sort(used.begin(), used.end());
    EXPECT_EQ(std::adjacent_find(used.begin(), used.end()), used.end());
    if (pairings_of(associate(params_for(AssociationMethod::kNearest), in)) < best.pairings) {
      ++nn_fewer;
    }
  }
  EXPECT_GT(with_pairings, 200);  // the cases are not trivially empty
  EXPECT_GT(nn_fewer, 0);         // and some are hard for nearest neighbour
}

// Landmarks at least 3 m apart and a well-known pose: every sighting has one compatible
// landmark, so both methods give the same pairings (and clutter far from all starts new
// landmarks in both).
TEST(Association, NearestAndJcbbAgreeWhenLandmarksAreFarApart) {
  RandomStream rng(7, 1);
  for (int trial = 0; trial < 50; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    const Pose2 pose(0.0, 0.0, 0.3 * rng.normal());
    AssociationInput in;
    in.P = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.01 * 0.01).asDiagonal();
    in.sensor_cov = Eigen::Vector2d(0.02 * 0.02, 0.01 * 0.01).asDiagonal();
    std::vector<Eigen::Vector2d> landmarks;
    for (int j = 0; j < 12; ++j) {
      landmarks.emplace_back(std::cos(j * kTwoPi / 12) * (5.0 + 3.0 * (j % 2)),
                             std::sin(j * kTwoPi / 12) * (5.0 + 3.0 * (j % 2)));
      in.candidates.push_back(candidate(j, pose, landmarks.back(), -1));
    }
    std::vector<int> expected;
    const double heading_error = 0.01 * rng.normal();  // named: argument order is unspecified
    const double y_error = 0.05 * rng.normal();
    const double x_error = 0.05 * rng.normal();
    const Pose2 truth = pose + Eigen::Vector3d(x_error, y_error, heading_error);
    for (int j = 0; j < 12; ++j) {
      if (rng.uniform() < 0.3) continue;
      const double bearing_noise = 0.01 * rng.normal();
      const double range_noise = 0.02 * rng.normal();
      in.z.push_back(observe_landmark(truth, landmarks[static_cast<std::size_t>(j)]) +
                     Eigen::Vector2d(range_noise, bearing_noise));
      expected.push_back(j);
    }
    in.z.emplace_back(2.0, 1.0);  // clutter, 2 m from the robot, far from every landmark
    expected.push_back(-1);
    const AssociationResult nn = associate(params_for(AssociationMethod::kNearest), in);
    const AssociationResult jcbb = associate(params_for(AssociationMethod::kJcbb), in);
    EXPECT_EQ(nn.candidate_of_z, jcbb.candidate_of_z);
    EXPECT_EQ(nn.starts_landmark, jcbb.starts_landmark);
    EXPECT_TRUE(nn.starts_landmark.back());
    // Sightings whose landmark is in the gate pair with it (a 1 % gate miss is allowed).
    int right = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) right += nn.candidate_of_z[i] == expected[i];
    EXPECT_GE(right, static_cast<int>(expected.size()) - 1);
  }
}

// Twelve sightings, twelve landmarks all compatible with each (huge pose uncertainty): a
// large tree.
AssociationInput twelve_all_compatible() {
  AssociationInput in;
  in.P = Eigen::Vector3d(25.0, 25.0, 1.0).asDiagonal();
  in.sensor_cov = Eigen::Matrix2d::Identity() * 0.01;
  for (int j = 0; j < 12; ++j) {
    in.candidates.push_back(candidate(j, Pose2::Zero(), Eigen::Vector2d(3.0, 0.2 * j), -1));
    in.z.push_back(observe_landmark(Pose2::Zero(), Eigen::Vector2d(3.0, 0.2 * j + 0.05)));
  }
  return in;
}

TEST(Association, TheSearchBudgetKeepsTheBestSoFar) {
  // A budget of 50 nodes still returns a valid, deterministic hypothesis.
  const AssociationInput in = twelve_all_compatible();
  AssociationParams p = params_for(AssociationMethod::kJcbb);
  p.jcbb_max_nodes = 50;
  const AssociationResult a = associate(p, in), b = associate(p, in);
  EXPECT_LE(a.nodes, 50);
  EXPECT_EQ(a.candidate_of_z, b.candidate_of_z);
  EXPECT_GT(pairings_of(a), 0);
  EXPECT_LE(a.joint_nis, chi_square_quantile(p.pairing_gate_probability, 2.0 * pairings_of(a)));
}

TEST(Association, TheBudgetCountsEveryPairingTriedAndSaysWhenItRanOut) {
  // The same wide problem: a budget far below its tree stops the search, and says so.
  const AssociationInput in = twelve_all_compatible();
  AssociationParams p = params_for(AssociationMethod::kJcbb);
  const AssociationResult whole = associate(p, in);
  EXPECT_FALSE(whole.budget_exhausted);
  ASSERT_GT(whole.nodes, 20);
  p.jcbb_max_nodes = whole.nodes / 2;
  const AssociationResult cut = associate(p, in);
  EXPECT_TRUE(cut.budget_exhausted);
  EXPECT_LT(cut.nodes, whole.nodes);
  EXPECT_GE(pairings_of(whole), pairings_of(cut));
}

TEST(Association, LandmarksAtOneSpotDoNotMultiplyTheSearch) {
  // Ten known landmarks at one spot, ten sightings of them: 10! equal hypotheses. The search
  // keeps one of each set of equals, so it pairs all ten within a small part of the budget.
  AssociationInput in;
  in.P = Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal();
  in.sensor_cov = Eigen::Vector2d(4e-4, 1e-4).asDiagonal();
  for (int j = 0; j < 10; ++j) {
    in.candidates.push_back(candidate(j, Pose2::Zero(), Eigen::Vector2d(2.0, 0.5), -1));
    in.z.push_back(observe_landmark(Pose2::Zero(), Eigen::Vector2d(2.0, 0.5 + 0.001 * j)));
  }
  const AssociationParams p = params_for(AssociationMethod::kJcbb);
  const AssociationResult r = associate(p, in);
  EXPECT_EQ(pairings_of(r), 10);
  EXPECT_FALSE(r.budget_exhausted);
  EXPECT_LT(r.nodes, 10000);
  std::vector<int> used = r.candidate_of_z;
  std::sort(used.begin(), used.end());
  EXPECT_EQ(std::unique(used.begin(), used.end()), used.end()) << "a landmark paired twice";
}

TEST(Association, RefusesSizesThatDoNotFit) {
  AssociationInput in;
  in.z = {Eigen::Vector2d(1.0, 0.0)};
  in.candidates = {candidate(1, Pose2::Zero(), Eigen::Vector2d(1.0, 0.0), 3)};  // P is 3x3
  EXPECT_THROW(associate(params_for(AssociationMethod::kNearest), in), std::invalid_argument);
}

// ---- simulated sensor failures ----

SimulationOptions seed_slam() {
  return load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/seed-slam.json").sim;
}

// Sightings keyed by (step, true landmark id), for comparing a run with failures against the
// perfect sensor's.
std::map<std::pair<std::size_t, int>, Sighting> true_sightings(const SimulatedRun& run) {
  std::map<std::pair<std::size_t, int>, Sighting> out;
  for (std::size_t k = 0; k < run.steps.size(); ++k) {
    const SimStep& s = run.steps[k];
    EXPECT_EQ(s.truth.size(), s.scan.size());
    for (std::size_t i = 0; i < s.scan.size() && i < s.truth.size(); ++i) {
      if (!s.truth[i].clutter) out[{k, s.truth[i].landmark_id}] = s.scan[i];
    }
  }
  return out;
}

// With the failures off, the scans are those of the perfect sensor, draw for draw: the
// sensor noise stream (number 3 of the seed) replayed through scan_landmarks gives the same
// bits, so runs without failures repeat exactly.
TEST(SensorFailures, OffByDefaultTheScansAreThePerfectSensorsBitForBit) {
  const SimulationOptions sim = seed_slam();
  const SimulatedRun run = simulate(sim);
  RandomStream sensor_noise(sim.seed, 3);
  Eigen::MatrixXd root;
  ASSERT_TRUE(psd_sqrt(sim.sensor.noise_cov, &root));  // the square root simulate() takes
  const Eigen::Matrix2d sqrt_q = root;
  std::size_t sightings = 0;
  for (const SimStep& s : run.steps) {
    const Scan expected =
        scan_landmarks(s.true_pose, sim.landmarks, sim.sensor, sqrt_q, &sensor_noise);
    ASSERT_EQ(s.scan.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      EXPECT_EQ(s.scan[i].landmark_id, expected[i].landmark_id);
      EXPECT_EQ(s.scan[i].range_m, expected[i].range_m);
      EXPECT_EQ(s.scan[i].bearing_rad, expected[i].bearing_rad);
      ASSERT_EQ(s.truth.size(), s.scan.size());
      EXPECT_FALSE(s.truth[i].clutter);
      EXPECT_EQ(s.truth[i].landmark_id, s.scan[i].landmark_id);
    }
    sightings += expected.size();
  }
  EXPECT_GT(sightings, 500u);
}

TEST(SensorFailures, MissedDetectionsLeaveTheOtherSightingsAsTheyWere) {
  SimulationOptions sim = seed_slam();
  const auto perfect = true_sightings(simulate(sim));
  sim.sensor.detection_probability = 0.7;
  const auto seen = true_sightings(simulate(sim));
  for (const auto& [key, o] : seen) {
    const auto it = perfect.find(key);
    ASSERT_NE(it, perfect.end());
    EXPECT_EQ(o.range_m, it->second.range_m);
    EXPECT_EQ(o.bearing_rad, it->second.bearing_rad);
  }
  // Binomial: 0.7 of the sightings within four standard deviations.
  const double n = static_cast<double>(perfect.size());
  EXPECT_NEAR(static_cast<double>(seen.size()), 0.7 * n, 4.0 * std::sqrt(n * 0.7 * 0.3));
}

TEST(SensorFailures, MisidentifiedSightingsReportAnotherLandmarksId) {
  SimulationOptions sim = seed_slam();
  const auto perfect = true_sightings(simulate(sim));
  sim.sensor.misidentification_probability = 0.2;
  const SimulatedRun run = simulate(sim);
  const auto reported = true_sightings(run);
  ASSERT_EQ(reported.size(), perfect.size());
  std::set<int> ids;
  for (const Landmark& l : sim.landmarks) ids.insert(l.id);
  std::map<int, int> wrong_as;  // reported id of the misidentified sightings of landmark 1
  int wrong = 0;
  for (const auto& [key, o] : reported) {
    const Sighting& truth = perfect.at(key);
    EXPECT_EQ(o.range_m, truth.range_m);
    EXPECT_EQ(o.bearing_rad, truth.bearing_rad);
    EXPECT_EQ(o.signature, truth.signature);
    EXPECT_TRUE(ids.count(o.landmark_id));
    if (o.landmark_id != key.second) {
      ++wrong;
      if (key.second == 1) ++wrong_as[o.landmark_id];
    }
  }
  const double n = static_cast<double>(perfect.size());
  EXPECT_NEAR(wrong, 0.2 * n, 4.0 * std::sqrt(n * 0.2 * 0.8));
  EXPECT_EQ(wrong_as.count(1), 0u);  // never its own id
  EXPECT_GE(wrong_as.size(), 4u);    // spread over the five others
}

TEST(SensorFailures, ClutterIsPoissonWithinTheSensorsReach) {
  SimulationOptions sim = seed_slam();
  const auto perfect = true_sightings(simulate(sim));
  sim.sensor.clutter_rate = 1.5;
  const SimulatedRun run = simulate(sim);
  const auto real = true_sightings(run);  // the real sightings are untouched
  ASSERT_EQ(real.size(), perfect.size());
  for (const auto& [key, o] : real) {
    EXPECT_EQ(o.landmark_id, perfect.at(key).landmark_id);
    EXPECT_EQ(o.range_m, perfect.at(key).range_m);
    EXPECT_EQ(o.bearing_rad, perfect.at(key).bearing_rad);
  }
  double count = 0.0, count_sq = 0.0;
  bool clutter_not_last = false;
  for (const SimStep& s : run.steps) {
    int c = 0;
    for (std::size_t i = 0; i < s.scan.size(); ++i) {
      if (!s.truth[i].clutter) {
        clutter_not_last = clutter_not_last || c > 0;
        continue;
      }
      ++c;
      EXPECT_GT(s.scan[i].range_m, 0.0);
      EXPECT_LE(s.scan[i].range_m, sim.sensor.max_range_m);
      EXPECT_GT(s.scan[i].bearing_rad, -kPi);
      EXPECT_LE(s.scan[i].bearing_rad, kPi);
      EXPECT_EQ(s.scan[i].signature, 0);
      EXPECT_GE(s.scan[i].landmark_id, 1);  // an id of the map
      EXPECT_LE(s.scan[i].landmark_id, 6);
    }
    count += c;
    count_sq += c * c;
  }
  const double steps = static_cast<double>(run.steps.size());
  const double mean = count / steps, variance = count_sq / steps - mean * mean;
  EXPECT_NEAR(mean, 1.5, 4.0 * std::sqrt(1.5 / steps));
  EXPECT_NEAR(variance, 1.5, 0.3);  // Poisson: variance = mean
  EXPECT_TRUE(clutter_not_last);    // mixed into the scan, not appended
}

// ---- outcome counting and the landmarks' true correspondence ----

// A hand-made SLAM record: the estimator calls its landmarks 7 and 9, started from sightings
// of true landmarks 2 and 1; a later sighting of 1 used as 7 is wrong, clutter used as 9 is
// accepted, a sighting of 2 starting landmark 11 is a duplicate, one of 1 left out missed.
// A robot at rest among true landmarks 1 at (0, 0) and 2 at (1, 0), a step per scan truth
// given, one sighting per truth (every sighting reads the same).
RunRecord still_slam_record(const std::vector<std::vector<SightingTruth>>& truth) {
  RunRecord r;
  r.problem = Problem::kSlam;
  r.true_landmarks = {Landmark{1, 0.0, 0.0, 0}, Landmark{2, 1.0, 0.0, 0}};
  for (std::size_t k = 0; k < truth.size(); ++k) {
    r.t_s.push_back(static_cast<double>(k));
    r.true_pose.push_back(Pose2::Zero());
    r.command.push_back(Control{});
    r.scan.emplace_back(truth[k].size(), Sighting{0, 1.0, 0.0, 0});
  }
  r.scan_truth = truth;
  return r;
}

// A track of `steps` steps at rest.
FilterTrack still_track(const std::string& name, const std::string& method, std::size_t steps) {
  FilterTrack t;
  t.name = name;
  t.association_method = method;
  t.mean.assign(steps, Pose2::Zero());
  t.pose_cov.assign(steps, Eigen::Matrix3d::Identity());
  return t;
}

TEST(AssociationOutcomes, CountEverySightingOnceAndScoreByTheFoundingSighting) {
  using Kind = SightingAssociation::Kind;
  const RunRecord r = still_slam_record(
      {{{false, 2}, {false, 1}}, {{false, 1}, {true, -1}, {false, 2}}, {{false, 1}, {true, -1}}});
  FilterTrack t = still_track("ekf", "nearest", 3);
  t.association = {{{Kind::kNewLandmark, 7}, {Kind::kNewLandmark, 9}},
                   {{Kind::kMatched, 7}, {Kind::kMatched, 9}, {Kind::kNewLandmark, 11}},
                   {{Kind::kRejected, -1}, {Kind::kRejected, -1}}};
  LandmarkEstimate e7{7, Eigen::Vector2d(1.1, 0.0), Eigen::Matrix2d::Identity() * 0.01, 2};
  LandmarkEstimate e9{9, Eigen::Vector2d(0.0, 0.2), Eigen::Matrix2d::Identity() * 0.01, 2};
  LandmarkEstimate e11{11, Eigen::Vector2d(5.0, 5.0), Eigen::Matrix2d::Identity() * 0.01, 1};
  t.snapshots = {LandmarkSnapshot{2, {e7, e9, e11}, {}}};
  t.first_seen_step = {0, 0, 1};

  const std::optional<AssociationOutcomes> a = association_outcomes(r, t);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->sightings, 7);
  EXPECT_EQ(a->new_landmarks, 2);
  EXPECT_EQ(a->wrong, 1);
  EXPECT_EQ(a->correct, 0);
  EXPECT_EQ(a->clutter_matched, 1);
  EXPECT_EQ(a->duplicate_landmarks, 1);
  EXPECT_EQ(a->missed, 1);
  EXPECT_EQ(a->clutter_rejected, 1);
  EXPECT_EQ(a->false_new_landmarks(), 1);
  EXPECT_EQ(a->clutter_accepted(), 1);

  // Landmark 2 is scored with 7 (0.1 m off), landmark 1 with 9 (0.2 m off); 11, a second
  // estimate of 2, is not.
  const FilterMetrics m = compute_metrics(r, t);
  ASSERT_EQ(m.landmarks.size(), 2u);
  EXPECT_EQ(m.landmarks_mapped, 2);
  EXPECT_NEAR(m.landmarks[0].error_m, 0.2, 1e-12);
  EXPECT_NEAR(m.landmarks[1].error_m, 0.1, 1e-12);
  EXPECT_EQ(m.landmarks[0].observations, 3);  // true sightings of landmark 1
  EXPECT_EQ(m.landmarks[1].observations, 2);
  EXPECT_EQ(m.association_method, "nearest");

  // Without the filter's association (a track that does not report it) nothing is counted
  // and landmarks are matched by id: neither 7, 9 nor 11 is a true landmark's id.
  t.association.clear();
  EXPECT_FALSE(association_outcomes(r, t).has_value());
  EXPECT_EQ(compute_metrics(r, t).landmarks_mapped, 0);
}

// FastSLAM reports the highest-weight particle's association, and the particle that founded
// a landmark of the final map may not have been the highest-weight one then. Its ids count
// the sightings (1-based, in scan order over the steps), so the founder is the sighting the
// id names: here landmark 2 (the second sighting of step 0, true landmark 1) and landmark 4
// (the second of step 1, clutter), although the association never started either.
TEST(AssociationOutcomes, LandmarksNamedBySightingOrdinalsAreScoredByThatSighting) {
  using Kind = SightingAssociation::Kind;
  const RunRecord r = still_slam_record(
      {{{false, 2}, {false, 1}}, {{false, 2}, {true, -1}}, {{false, 1}, {false, 2}}});
  FilterTrack t = still_track("fastslam2", "jcbb", 3);
  // Step 0's best particle left its second sighting out; another particle started 2 from it.
  t.association = {{{Kind::kNewLandmark, 1}, {Kind::kRejected, -1}},
                   {{Kind::kMatched, 1}, {Kind::kRejected, -1}},
                   {{Kind::kMatched, 2}, {Kind::kMatched, 1}}};
  const LandmarkEstimate e1{1, Eigen::Vector2d(1.1, 0.0), Eigen::Matrix2d::Identity() * 0.01, 3};
  const LandmarkEstimate e2{2, Eigen::Vector2d(0.0, 0.2), Eigen::Matrix2d::Identity() * 0.01, 2};
  const LandmarkEstimate e4{4, Eigen::Vector2d(3.0, 0.0), Eigen::Matrix2d::Identity() * 0.01, 1};
  t.snapshots = {LandmarkSnapshot{2, {e1, e2, e4}, {}}};
  t.first_seen_step = {0, 0, 1};

  // Read from the association alone, 2 and 4 have no founder: the sighting matched with 2 is
  // wrong, both count as spurious and true landmark 1 as unmapped.
  const std::optional<AssociationOutcomes> by_association = association_outcomes(r, t);
  ASSERT_TRUE(by_association.has_value());
  EXPECT_EQ(by_association->correct, 2);
  EXPECT_EQ(by_association->wrong, 1);
  EXPECT_EQ(by_association->spurious_landmarks, 2);
  EXPECT_EQ(compute_metrics(r, t).landmarks_mapped, 1);

  t.landmark_ids_are_sighting_ordinals = true;
  const std::optional<AssociationOutcomes> a = association_outcomes(r, t);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->sightings, 6);
  EXPECT_EQ(a->correct, 3);
  EXPECT_EQ(a->wrong, 0);
  EXPECT_EQ(a->spurious_landmarks, 1);  // 4, founded by clutter
  const FilterMetrics m = compute_metrics(r, t);
  EXPECT_EQ(m.landmarks_mapped, 2);
  ASSERT_EQ(m.landmarks.size(), 2u);
  EXPECT_NEAR(m.landmarks[0].error_m, 0.2, 1e-12);  // true landmark 1, estimated by 2
  EXPECT_NEAR(m.landmarks[1].error_m, 0.1, 1e-12);  // true landmark 2, estimated by 1

  // An id beyond the sightings of the run names no founder.
  t.snapshots.back().landmarks.push_back(
      LandmarkEstimate{7, Eigen::Vector2d(0.0, 0.0), Eigen::Matrix2d::Identity(), 1});
  EXPECT_EQ(association_outcomes(r, t)->spurious_landmarks, 2);
}

// ---- the shipped association scenarios ----

struct Outcome {
  FilterMetrics metrics;
  AssociationOutcomes counts;
};

// Runs a shipped scenario (optionally with other association methods) and scores it.
std::map<std::string, Outcome> run_shipped(
    const std::string& name,
    const std::vector<std::pair<std::string, AssociationMethod>>& association = {}) {
  const Scenario s =
      load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/" + name + ".json");
  SimulationOptions sim = s.sim;
  if (!association.empty()) sim.estimators.association_by_filter = association;
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = s.filters;
  options.unscented = s.unscented;
  const RunRecord record = run_filters(sim, simulate(sim), options);
  // The sightings of the run and how many of them were clutter, from the record itself.
  int sightings = 0, clutter = 0;
  for (std::size_t k = 0; k < record.scan.size(); ++k) {
    sightings += static_cast<int>(record.scan[k].size());
    for (const SightingTruth& t : record.scan_truth[k]) clutter += t.clutter ? 1 : 0;
  }
  std::map<std::string, Outcome> out;
  for (const FilterTrack& t : record.filters) {
    FilterMetrics m = compute_metrics(record, t);
    EXPECT_EQ(m.status, TrackStatus::kOk) << t.name;
    if (!m.association) return {};  // the filter does not report its association
    const AssociationOutcomes counts = *m.association;
    // Every sighting has exactly one outcome: the real ones and the false ones apart.
    EXPECT_EQ(counts.sightings, sightings) << t.name;
    EXPECT_EQ(counts.correct + counts.wrong + counts.missed + counts.new_landmarks +
                  counts.duplicate_landmarks,
              sightings - clutter)
        << t.name;
    EXPECT_EQ(counts.clutter_rejected + counts.clutter_matched + counts.clutter_landmarks, clutter)
        << t.name;
    out[t.name] = Outcome{std::move(m), counts};
  }
  return out;
}

// The counts scenarios/README.md states for close-landmarks.json (seed 2, 0.2 clutter
// sightings per scan): nearest neighbour takes neighbouring posts and loses the robot,
// JCBB pairs none wrongly; both leave every false sighting out.
TEST(ShippedScenarios, CloseLandmarksNearestFailsAndJcbbHolds) {
  const auto r = run_shipped("close-landmarks");
  ASSERT_FALSE(r.empty()) << "an estimator did not report its association";
  const Outcome& nearest = r.at("ekf");
  const Outcome& jcbb = r.at("ukf");
  EXPECT_EQ(nearest.metrics.association_method, "nearest");
  EXPECT_EQ(jcbb.metrics.association_method, "jcbb");
  EXPECT_EQ(nearest.counts.sightings, 972);
  EXPECT_EQ(nearest.counts.correct, 148);
  EXPECT_EQ(nearest.counts.wrong, 242);
  EXPECT_EQ(nearest.counts.missed, 368);
  EXPECT_EQ(nearest.counts.clutter_rejected, 214);
  EXPECT_EQ(nearest.counts.clutter_accepted(), 0);
  EXPECT_EQ(jcbb.counts.correct, 748);
  EXPECT_EQ(jcbb.counts.wrong, 0);
  EXPECT_EQ(jcbb.counts.missed, 10);
  EXPECT_EQ(jcbb.counts.clutter_rejected, 214);
  EXPECT_EQ(jcbb.counts.clutter_accepted(), 0);
  EXPECT_GT(nearest.metrics.position_rmse_m, 0.5);
  EXPECT_LT(jcbb.metrics.position_rmse_m, 0.2);
  EXPECT_LT(*jcbb.metrics.anees, 5.0);

  // The method, not the filter: swapped, the EKF holds and the UKF fails.
  const auto swapped = run_shipped(
      "close-landmarks", {{"ekf", AssociationMethod::kJcbb}, {"ukf", AssociationMethod::kNearest}});
  EXPECT_EQ(swapped.at("ekf").counts.wrong, 0);
  EXPECT_LT(swapped.at("ekf").metrics.position_rmse_m, 0.2);
  EXPECT_GT(swapped.at("ukf").counts.wrong, 100);
  EXPECT_GT(swapped.at("ukf").metrics.position_rmse_m, 0.5);
}

// misidentified.json: one sighting in twenty misread, 0.1 clutter sightings per scan.
TEST(ShippedScenarios, MisidentifiedKnownIdentitiesGoAstrayAndTheGateHolds) {
  const auto r = run_shipped("misidentified");
  ASSERT_FALSE(r.empty()) << "an estimator did not report its association";
  const Outcome& known = r.at("ekf");
  const Outcome& nearest = r.at("ukf");
  EXPECT_EQ(known.counts.sightings, 743);
  EXPECT_EQ(known.counts.correct, 680);
  EXPECT_EQ(known.counts.wrong, 36);
  EXPECT_EQ(known.counts.clutter_accepted(), 27);
  EXPECT_EQ(nearest.counts.correct, 704);
  EXPECT_EQ(nearest.counts.wrong, 0);
  EXPECT_EQ(nearest.counts.missed, 12);
  EXPECT_EQ(nearest.counts.clutter_rejected, 27);
  EXPECT_GT(known.metrics.position_rmse_m, 0.05);
  EXPECT_LT(nearest.metrics.position_rmse_m, 0.01);
  EXPECT_GT(*known.metrics.anees, 100.0);
  EXPECT_LT(*nearest.metrics.anees, 5.0);
  // JCBB holds as well.
  const auto jcbb = run_shipped(
      "misidentified", {{"ekf", AssociationMethod::kJcbb}, {"ukf", AssociationMethod::kJcbb}});
  EXPECT_EQ(jcbb.at("ekf").counts.wrong, 0);
  EXPECT_LT(jcbb.at("ekf").metrics.position_rmse_m, 0.01);
}

// SLAM without identities on the lab exercise's scenario: both methods map the six landmarks, each
// once, with errors like those of known identities (scored through the founding sightings,
// since the estimators number their landmarks themselves).
TEST(ShippedScenarios, SeedSlamWithoutIdentitiesMapsEveryLandmarkOnce) {
  const auto known = run_shipped("seed-slam");
  ASSERT_FALSE(known.empty()) << "an estimator did not report its association";
  const auto r = run_shipped(
      "seed-slam", {{"ekf", AssociationMethod::kNearest}, {"ukf", AssociationMethod::kJcbb}});
  for (const char* f : {"ekf", "ukf"}) {
    SCOPED_TRACE(f);
    const Outcome& o = r.at(f);
    EXPECT_EQ(o.metrics.landmarks_mapped, 6);
    EXPECT_EQ(o.counts.new_landmarks, 6);
    EXPECT_EQ(o.counts.false_new_landmarks(), 0);
    EXPECT_EQ(o.counts.wrong, 0);
    EXPECT_LE(o.counts.missed, 12);  // the 1 % the gate leaves out
    EXPECT_LT(*o.metrics.landmark_rmse_m, 1.5 * *known.at(f).metrics.landmark_rmse_m);
    EXPECT_EQ(known.at(f).counts.correct + known.at(f).counts.new_landmarks, 627);
  }
}

}  // namespace
}  // namespace slamlab
