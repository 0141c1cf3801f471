// The particle filters (pf, fastslam1, fastslam2) through their public interfaces: the shared
// pieces (log-weight normalization, low-variance resampling, the persistent landmark tree)
// against plain references; pf against the Kalman filter on a nearly linear-Gaussian
// update as the particle count grows; no NaN when every likelihood underflows; FastSLAM
// 2.0's proposal and importance weight against the closed form of a linear-Gaussian model;
// FastSLAM on seed-slam against the EKF; Monte-Carlo consistency of pf on seed-localization.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/angles.hpp"
#include "core/estimator.hpp"
#include "core/fastslam.hpp"
#include "core/landmark_tree.hpp"
#include "core/particle_filter.hpp"
#include "core/particle_support.hpp"
#include "core/random.hpp"
#include "core/range_bearing.hpp"
#include "metrics/chi_square.hpp"
#include "metrics/metrics.hpp"
#include "metrics/montecarlo.hpp"
#include "record/run_loop.hpp"
#include "results/record_io.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"
#include "support/random_matrices.hpp"
#include "support/sanitizers.hpp"

namespace slamlab {
namespace {

Eigen::Matrix2d diag2(double a, double b) { return Eigen::Vector2d(a, b).asDiagonal(); }
Eigen::Matrix3d diag3(double a, double b, double c) {
  return Eigen::Vector3d(a, b, c).asDiagonal();
}

Sighting sighting(int id, const Pose2& pose, const Eigen::Vector2d& landmark) {
  const Eigen::Vector2d z = observe_landmark(pose, landmark);
  return Sighting{id, z(0), z(1), 0};
}

double sum(const std::vector<PoseSample>& samples) {
  double s = 0.0;
  for (const PoseSample& p : samples) s += p.weight;
  return s;
}

// ---------------------------------------------------------------------------------------
// Shared pieces.

TEST(ParticleSupport, LogWeightsOfUnderflowingLikelihoodsNormalizeWithoutNaN) {
  // exp(-1e5) is 0 as a double: plain weights would be 0 / 0.
  std::vector<double> log_w{-1e5, -1e5 - 1.0, -1e5 - 2.0};
  std::vector<double> w;
  ASSERT_TRUE(normalize_log_weights(&log_w, &w));
  const double z = 1.0 + std::exp(-1.0) + std::exp(-2.0);
  EXPECT_NEAR(w[0], 1.0 / z, 1e-15);
  EXPECT_NEAR(w[1], std::exp(-1.0) / z, 1e-15);
  EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-15);
  // Nothing finite: refused, and nothing changed.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> hopeless{-inf, std::nan(""), -inf};
  std::vector<double> kept{0.2, 0.3, 0.5};
  EXPECT_FALSE(normalize_log_weights(&hopeless, &kept));
  EXPECT_EQ(kept, (std::vector<double>{0.2, 0.3, 0.5}));
  // A NaN among finite entries counts as impossible.
  std::vector<double> mixed{0.0, std::nan(""), 0.0};
  ASSERT_TRUE(normalize_log_weights(&mixed, &w));
  EXPECT_EQ(w[1], 0.0);
  EXPECT_NEAR(w[0], 0.5, 1e-15);
}

TEST(ParticleSupport, LowVarianceResamplingKeepsCountAndCopiesInProportion) {
  RandomStream rng(7, 0);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + trial * 7;
    std::vector<double> w(static_cast<std::size_t>(n));
    double total = 0.0;
    for (double& x : w) total += (x = rng.uniform() * rng.uniform());
    for (double& x : w) x /= total;
    const int count = 50 + trial;
    const std::vector<int> chosen = low_variance_resample(w, count, &rng);
    ASSERT_EQ(static_cast<int>(chosen.size()), count);
    std::vector<int> copies(static_cast<std::size_t>(n), 0);
    for (int i : chosen) {
      ASSERT_GE(i, 0);
      ASSERT_LT(i, n);
      ++copies[static_cast<std::size_t>(i)];
    }
    // Systematic resampling: particle i gets floor or ceil of count * w_i copies.
    for (int i = 0; i < n; ++i) {
      const double expected = count * w[static_cast<std::size_t>(i)];
      EXPECT_GE(copies[static_cast<std::size_t>(i)], std::floor(expected) - 1e-9);
      EXPECT_LE(copies[static_cast<std::size_t>(i)], std::ceil(expected) + 1e-9);
    }
    EXPECT_TRUE(std::is_sorted(chosen.begin(), chosen.end()));
  }
}

TEST(ParticleSupport, WeightedPoseStatisticsUseTheCircularMeanAcrossPi) {
  // Two headings either side of pi: the mean is pi, not 0, and the spread is small.
  const std::vector<Pose2> poses{Pose2(0, 0, kPi - 0.1), Pose2(2, 0, -kPi + 0.1)};
  Pose2 mean;
  Eigen::Matrix3d cov;
  weighted_pose_statistics(poses, {0.5, 0.5}, &mean, &cov);
  EXPECT_NEAR(std::abs(mean(2)), kPi, 1e-12);
  EXPECT_NEAR(mean(0), 1.0, 1e-15);
  EXPECT_NEAR(cov(2, 2), 0.01, 1e-12);
  EXPECT_NEAR(cov(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(cov(0, 2)), 0.1, 1e-12);
}

// ---------------------------------------------------------------------------------------
// The landmark tree.

ParticleLandmark landmark_with(int id, double x) {
  ParticleLandmark l;
  l.id = id;
  l.mean_m = Eigen::Vector2d(x, -x);
  l.cov_m2 = diag2(x * x + 1, 2);
  l.observations = id % 7;
  return l;
}

TEST(LandmarkTree, ReadsAndWritesMatchAPlainVector) {
  RandomStream rng(3, 0);
  LandmarkTree tree;
  std::vector<ParticleLandmark> plain;
  std::vector<LandmarkTree> old_versions;
  std::vector<std::vector<ParticleLandmark>> old_plain;
  for (int op = 0; op < 3000; ++op) {
    if (plain.empty() || rng.uniform() < 0.3) {
      plain.push_back(landmark_with(op, rng.normal()));
      tree.push_back(plain.back());
    } else {
      const int slot = static_cast<int>(rng.uniform() * static_cast<double>(plain.size()));
      plain[static_cast<std::size_t>(slot)] = landmark_with(op, rng.normal());
      tree.set(slot, plain[static_cast<std::size_t>(slot)]);
    }
    if (op % 500 == 0) {  // keep some versions: writes must not show in them
      old_versions.push_back(tree);
      old_plain.push_back(plain);
    }
  }
  ASSERT_EQ(tree.size(), static_cast<int>(plain.size()));
  for (int s = 0; s < tree.size(); ++s) {
    EXPECT_EQ(tree.at(s).id, plain[static_cast<std::size_t>(s)].id);
    EXPECT_EQ(tree.at(s).mean_m, plain[static_cast<std::size_t>(s)].mean_m);
    EXPECT_EQ(tree.at(s).cov_m2, plain[static_cast<std::size_t>(s)].cov_m2);
  }
  int visited = 0;
  tree.for_each([&](int slot, const ParticleLandmark& l) {
    EXPECT_EQ(slot, visited);
    EXPECT_EQ(l.id, plain[static_cast<std::size_t>(slot)].id);
    ++visited;
  });
  EXPECT_EQ(visited, tree.size());
  for (std::size_t v = 0; v < old_versions.size(); ++v) {
    ASSERT_EQ(old_versions[v].size(), static_cast<int>(old_plain[v].size()));
    for (int s = 0; s < old_versions[v].size(); ++s) {
      EXPECT_EQ(old_versions[v].at(s).id, old_plain[v][static_cast<std::size_t>(s)].id);
    }
  }
}

TEST(LandmarkTree, CopiesShareStorageAndAWriteCopiesOnlyItsPath) {
  const std::int64_t before = LandmarkTree::live_nodes();
  {
    LandmarkTree tree;
    constexpr int kLandmarks = 1024;  // height 10
    for (int i = 0; i < kLandmarks; ++i) tree.push_back(landmark_with(i, i));
    const std::int64_t one_tree = LandmarkTree::live_nodes() - before;
    EXPECT_EQ(one_tree, 2 * kLandmarks - 1);  // a complete binary tree
    // Resampling 500 copies of the particle: no landmark is copied.
    std::vector<LandmarkTree> copies(500, tree);
    EXPECT_EQ(LandmarkTree::live_nodes() - before, one_tree);
    // Updating one landmark in each copy: 11 new nodes per copy (the root-to-leaf path).
    for (std::size_t c = 0; c < copies.size(); ++c)
      copies[c].set(static_cast<int>(c), landmark_with(-1, 0.5));
    EXPECT_EQ(LandmarkTree::live_nodes() - before, one_tree + 500 * 11);
    EXPECT_EQ(copies[3].at(3).id, -1);
    EXPECT_EQ(copies[3].at(4).id, 4);
    EXPECT_EQ(tree.at(3).id, 3);
    std::cout << "[ measured ] 1024 landmarks: " << one_tree
              << " nodes; 500 copies with one write each: " << 500 * 11
              << " more (a plain copy would be " << 500 * 1024 << " landmarks)\n";
  }
  EXPECT_EQ(LandmarkTree::live_nodes(), before);  // all freed (no cycles)
}

// ---------------------------------------------------------------------------------------
// pf.

EstimatorSetup localization_setup(int particles, std::uint64_t seed) {
  EstimatorSetup setup;
  setup.problem = Problem::kLocalization;
  setup.initial_pose = Pose2(0.0, 0.0, 0.0);
  setup.initial_cov = diag3(0.1 * 0.1, 0.1 * 0.1, 0.005 * 0.005);
  setup.noise.sensor_cov = diag2(0.1 * 0.1, 0.003 * 0.003);
  setup.known_map = {Landmark{1, 50.0, 0.0, 0}, Landmark{2, 0.0, 50.0, 0}};
  setup.particles.count = particles;
  setup.particles.resample_threshold = 0.0;  // the weighted particles themselves
  setup.random_seed = seed;
  return setup;
}

TEST(ParticleFilterPf, MeanAndCovarianceApproachTheKalmanFiltersAsParticlesGrow) {
  // A nearly linear-Gaussian update: landmarks 50 m away, so over the prior's 0.1 m the
  // range-bearing model is linear to about 1e-4 of its noise, and the EKF's posterior is the
  // exact one. The particle posterior's error against it, in the EKF's own standard
  // deviations, must shrink as 1/sqrt(particles).
  const Pose2 truth(0.08, -0.05, 0.004);
  const Scan scan{sighting(1, truth, {50.0, 0.0}), sighting(2, truth, {0.0, 50.0})};
  auto ekf = make_estimator("ekf", localization_setup(1, 1));
  ASSERT_TRUE(ekf->update(scan));
  const Pose2 m_ekf = ekf->pose_mean();
  const Eigen::Matrix3d P_ekf = ekf->pose_covariance();
  const Eigen::Matrix3d L_inv = P_ekf.llt().matrixL().solve(Eigen::Matrix3d::Identity());

  const std::vector<int> counts{100, 1000, 10000};
  std::vector<double> mean_error, cov_error;
  constexpr int kSeeds = 8;
  for (int count : counts) {
    double me = 0.0, ce = 0.0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      auto pf = make_estimator("pf", localization_setup(count, static_cast<std::uint64_t>(seed)));
      ASSERT_TRUE(pf->update(scan));
      Eigen::Vector3d e = pf->pose_mean() - m_ekf;
      e(2) = angle_diff(pf->pose_mean()(2), m_ekf(2));
      me += (L_inv * e).norm();
      ce +=
          (L_inv * pf->pose_covariance() * L_inv.transpose() - Eigen::Matrix3d::Identity()).norm();
      EXPECT_NEAR(sum(pf->pose_samples()), 1.0, 1e-12);
    }
    mean_error.push_back(me / kSeeds);
    cov_error.push_back(ce / kSeeds);
    std::cout << "[ measured ] pf " << count << " particles: mean error " << mean_error.back()
              << " sigma, covariance error " << cov_error.back() << " (whitened, Frobenius)\n";
  }
  // 100x the particles: 10x smaller errors in theory; ask for 4x.
  EXPECT_LT(mean_error[2], mean_error[0] / 4);
  EXPECT_LT(cov_error[2], cov_error[0] / 4);
  EXPECT_LT(mean_error[1], mean_error[0]);
  EXPECT_LT(cov_error[1], cov_error[0]);
  EXPECT_LT(mean_error[2], 0.05);
  EXPECT_LT(cov_error[2], 0.1);
}

TEST(ParticleFilterPf, ResamplingKeepsTheCountAndTheWeightSum) {
  EstimatorSetup setup = localization_setup(300, 5);
  setup.particles.resample_threshold = 1.0;  // every update
  setup.noise.process_cov = diag3(1e-4, 1e-4, 1e-6);
  ParticleFilter pf(setup);
  const Pose2 truth(0.05, 0.02, 0.0);
  for (int k = 0; k < 5; ++k) {
    // The resampling an update asks for is done at the start of the next step.
    ASSERT_TRUE(pf.predict(Control{0.0, 0.0}, 0.1));
    EXPECT_EQ(pf.resample_count(), k);
    std::vector<PoseSample> samples = pf.pose_samples();
    ASSERT_EQ(samples.size(), 300u);
    EXPECT_NEAR(sum(samples), 1.0, 1e-12);
    if (k > 0) {
      for (const PoseSample& s : samples) EXPECT_DOUBLE_EQ(s.weight, 1.0 / 300);
    }
    ASSERT_TRUE(pf.update({sighting(1, truth, {50.0, 0.0}), sighting(2, truth, {0.0, 50.0})}));
    samples = pf.pose_samples();
    ASSERT_EQ(samples.size(), 300u);
    EXPECT_NEAR(sum(samples), 1.0, 1e-12);
  }
  // Below the threshold only: 0 never resamples.
  setup.particles.resample_threshold = 0.0;
  ParticleFilter never(setup);
  ASSERT_TRUE(never.update({sighting(1, truth, {50.0, 0.0})}));
  EXPECT_EQ(never.resample_count(), 0);
  EXPECT_LT(never.effective_sample_size(), 300.0);
  EXPECT_NEAR(sum(never.pose_samples()), 1.0, 1e-12);
}

TEST(ParticleFilterPf, UnderflowingAndImpossibleLikelihoodsNeverGiveNaN) {
  EstimatorSetup setup = localization_setup(200, 9);
  ParticleFilter pf(setup);
  // A sighting 1 km off in range: every likelihood is about exp(-5e7), 0 as a double.
  Sighting far = sighting(1, Pose2::Zero(), {50.0, 0.0});
  far.range_m += 1000.0;
  ASSERT_TRUE(pf.update({far}));
  EXPECT_TRUE(pf.pose_mean().allFinite());
  EXPECT_TRUE(pf.pose_covariance().allFinite());
  EXPECT_NEAR(sum(pf.pose_samples()), 1.0, 1e-12);
  EXPECT_EQ(pf.weight_recoveries(), 0);  // log weights: no underflow at all
  // A non-finite sighting: no particle has a finite likelihood; the weights are kept.
  const std::vector<PoseSample> before = pf.pose_samples();
  Sighting broken = sighting(2, Pose2::Zero(), {0.0, 50.0});
  broken.range_m = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(pf.update({broken}));
  EXPECT_EQ(pf.weight_recoveries(), 1);
  const std::vector<PoseSample> after = pf.pose_samples();
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t i = 0; i < after.size(); ++i) EXPECT_EQ(after[i].weight, before[i].weight);
  EXPECT_TRUE(pf.pose_mean().allFinite());
  // FastSLAM the same.
  EstimatorSetup slam = setup;
  slam.problem = Problem::kSlam;
  FastSlam fs(slam, FastSlam::Version::k2);
  ASSERT_TRUE(fs.update({sighting(1, Pose2::Zero(), {50.0, 0.0})}));
  ASSERT_TRUE(fs.predict(Control{0.0, 0.0}, 0.1));
  ASSERT_TRUE(fs.update({broken}));
  broken.landmark_id = 1;
  ASSERT_TRUE(fs.predict(Control{0.0, 0.0}, 0.1));
  ASSERT_TRUE(fs.update({broken}));
  EXPECT_EQ(fs.weight_recoveries(), 1);
  EXPECT_TRUE(fs.pose_mean().allFinite());
  EXPECT_NEAR(sum(fs.pose_samples()), 1.0, 1e-12);
}

TEST(ParticleFilterPf, ZeroInitialCovariancePutsEveryParticleAtThePose) {
  EstimatorSetup setup = localization_setup(50, 2);
  setup.initial_pose = Pose2(1.0, 2.0, 3.0);
  setup.initial_cov.setZero();
  ParticleFilter pf(setup);
  for (const PoseSample& s : pf.pose_samples()) EXPECT_EQ(s.pose, setup.initial_pose);
  EXPECT_EQ(pf.pose_covariance(), Eigen::Matrix3d::Zero());
}

TEST(ParticleFilterPf, SameSeedSameBitsOtherSeedOtherParticles) {
  auto run = [](std::uint64_t seed) {
    EstimatorSetup setup = localization_setup(100, seed);
    setup.noise.control_cov = diag2(1e-4, 1e-4);
    setup.particles.resample_threshold = 0.5;
    ParticleFilter pf(setup);
    const Pose2 truth(0.05, 0.02, 0.0);
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(pf.predict(Control{0.1, 0.1}, 0.1));
      EXPECT_TRUE(pf.update({sighting(1, truth, {50.0, 0.0})}));
    }
    return pf.pose_samples();
  };
  const std::vector<PoseSample> a = run(4), b = run(4), c = run(5);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pose, b[i].pose);
    EXPECT_EQ(a[i].weight, b[i].weight);
  }
  EXPECT_NE(a[0].pose, c[0].pose);
}

// ---------------------------------------------------------------------------------------
// FastSLAM 2.0's proposal and weight on a linear-Gaussian model, against the closed form:
// z_i = A_i x + B_i m_i + v_i, x ~ N(x_hat, P), m_i ~ N(mu_i, Sigma_i), v_i ~ N(0, Q), so the
// stacked z is Gaussian with mean A x_hat + B mu and covariance A P A^T + diag(B Sigma B^T + Q),
// and x given z is the Kalman posterior.

TEST(FastSlam2, ProposalAndWeightEqualTheClosedFormOnALinearGaussianModel) {
  RandomStream rng(11, 0);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + trial % 4;
    const Eigen::Matrix3d a3 = testing::random_matrix(3, 3, &rng);
    const Eigen::Matrix3d P = 0.05 * (a3 * a3.transpose() + 0.2 * Eigen::Matrix3d::Identity());
    const Pose2 x_hat = Pose2(rng.normal(), rng.normal(), 0.3 * rng.normal());
    const Eigen::Matrix2d q2 = testing::random_matrix(2, 2, &rng);
    const Eigen::Matrix2d Q = 0.01 * (q2 * q2.transpose() + 0.3 * Eigen::Matrix2d::Identity());
    std::vector<Eigen::Matrix<double, 2, 3>> A(n);
    std::vector<Eigen::Matrix2d> B(n), Sigma(n);
    std::vector<Eigen::Vector2d> mu(n), z(n);
    for (int i = 0; i < n; ++i) {
      A[i] = testing::random_matrix(2, 3, &rng);
      B[i] = testing::random_matrix(2, 2, &rng);
      const Eigen::Matrix2d s2 = testing::random_matrix(2, 2, &rng);
      Sigma[i] = 0.02 * (s2 * s2.transpose() + 0.1 * Eigen::Matrix2d::Identity());
      mu[i] = Eigen::Vector2d(rng.normal(), rng.normal());
      z[i] = A[i] * x_hat + B[i] * mu[i] + 0.3 * Eigen::Vector2d(rng.normal(), rng.normal());
    }
    // Linear, so no heading is wrapped: keep x_hat's heading small and the proposal's
    // heading wrap out of the way.
    const Fastslam2Proposal p =
        fastslam2_proposal(x_hat, P, Sigma, Q,
                           [&](const Pose2& x, int i, Eigen::Vector2d* nu,
                               Eigen::Matrix<double, 2, 3>* H_pose, Eigen::Matrix2d* H_landmark) {
                             *nu = z[i] - (A[i] * x + B[i] * mu[i]);
                             *H_pose = A[i];
                             *H_landmark = B[i];
                           });
    ASSERT_TRUE(p.ok);

    const int m = 2 * n;
    Eigen::MatrixXd A_all(m, 3), S_all = Eigen::MatrixXd::Zero(m, m);
    Eigen::VectorXd nu_all(m);
    for (int i = 0; i < n; ++i) {
      A_all.middleRows<2>(2 * i) = A[i];
      S_all.block<2, 2>(2 * i, 2 * i) = B[i] * Sigma[i] * B[i].transpose() + Q;
      nu_all.segment<2>(2 * i) = z[i] - (A[i] * x_hat + B[i] * mu[i]);
    }
    const Eigen::MatrixXd S_z = A_all * P * A_all.transpose() + S_all;
    const Eigen::LLT<Eigen::MatrixXd> llt(S_z);
    const double log_det = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
    const double closed_form =
        -0.5 * nu_all.dot(llt.solve(nu_all)) - 0.5 * m * std::log(kTwoPi) - 0.5 * log_det;
    EXPECT_NEAR(p.log_weight, closed_form, 1e-9 * (1.0 + std::abs(closed_form)))
        << "trial " << trial;
    // The information form of the proposal (Probabilistic Robotics Table 13.3) and its mean.
    const Eigen::Matrix3d info = P.inverse() + A_all.transpose() * S_all.inverse() * A_all;
    const Eigen::Matrix3d Sigma_x = info.inverse();
    const Eigen::Vector3d mean = x_hat + Sigma_x * A_all.transpose() * S_all.inverse() * nu_all;
    EXPECT_LT((p.cov - Sigma_x).norm(), 1e-10 * Sigma_x.norm()) << "trial " << trial;
    Eigen::Vector3d d = p.mean - mean;
    d(2) = angle_diff(p.mean(2), mean(2));
    EXPECT_LT(d.norm(), 1e-9 * (1.0 + mean.norm())) << "trial " << trial;
    // FastSLAM 1.0's weight (no pose term) would be wrong here: the pose part matters.
    const Eigen::LLT<Eigen::MatrixXd> llt1(S_all);
    const double without_pose = -0.5 * nu_all.dot(llt1.solve(nu_all)) - 0.5 * m * std::log(kTwoPi) -
                                llt1.matrixL().toDenseMatrix().diagonal().array().log().sum();
    EXPECT_GT(std::abs(without_pose - closed_form), 1e-3);
  }
}

TEST(FastSlam, NewLandmarkStartsAtTheInverseSightingWithJzQJzT) {
  EstimatorSetup setup;
  setup.problem = Problem::kSlam;
  setup.initial_pose = Pose2(0.3, -0.2, 0.7);
  setup.noise.sensor_cov = diag2(0.01 * 0.01, 0.02 * 0.02);
  setup.particles.count = 5;
  for (FastSlam::Version version : {FastSlam::Version::k1, FastSlam::Version::k2}) {
    FastSlam fs(setup, version);
    const Sighting o{42, 1.5, 0.4, 0};
    ASSERT_TRUE(fs.update({o}));
    ASSERT_EQ(fs.landmark_count(), 1);
    const std::vector<LandmarkEstimate> map = fs.landmarks();
    Eigen::Matrix2d J_m_z;
    const Eigen::Vector2d mean =
        landmark_from_sighting(setup.initial_pose, Eigen::Vector2d(1.5, 0.4), nullptr, &J_m_z);
    EXPECT_EQ(map[0].id, 42);
    EXPECT_LT((map[0].mean_m - mean).norm(), 1e-14);
    EXPECT_LT((map[0].cov_m2 - J_m_z * setup.noise.sensor_cov * J_m_z.transpose()).norm(), 1e-18);
    EXPECT_EQ(map[0].observations, 1);
    const std::vector<SightingAssociation> a = fs.last_association();
    ASSERT_EQ(a.size(), 1u);
    EXPECT_EQ(a[0].kind, SightingAssociation::Kind::kNewLandmark);
    EXPECT_EQ(a[0].landmark_id, 42);
  }
}

// ---------------------------------------------------------------------------------------
// The seed scenarios.

Scenario load(const std::string& file) {
  return load_scenario(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/" + file);
}

// One filter over one simulated run, with the particle settings the run options lack.
FilterMetrics run_one(const Scenario& s, const SimulatedRun& run, const std::string& filter,
                      int particles, std::uint64_t filter_seed,
                      AssociationMethod method = AssociationMethod::kKnown) {
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = {};
  options.snapshot_every = 1 << 30;
  RunRecord record = run_filters(s.sim, run, options);  // steps only, no filters
  EstimatorSetup setup = estimator_setup(s.sim, s.problem, s.unscented);
  setup.particles.count = particles;
  setup.random_seed = filter_seed;
  setup.association.method = method;
  setup.association.candidate_range_m = 2.0 * s.sim.sensor.max_range_m;
  std::unique_ptr<Estimator> estimator = make_estimator(filter, setup);
  FilterTrack track;
  track.name = filter;
  feed_estimator(estimator.get(), record, s.problem == Problem::kSlam, 1 << 30, &track);
  record.filters.push_back(track);
  return compute_metrics(record, record.filters.back());
}

// Mean landmark RMSE of a filter over simulation seeds 1..seeds.
double mean_landmark_rmse(Scenario s, const std::string& filter, int particles, int seeds) {
  double total = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    s.sim.seed = static_cast<std::uint64_t>(seed);
    const FilterMetrics m = run_one(s, simulate(s.sim), filter, particles, 100 + seed);
    EXPECT_EQ(m.status, TrackStatus::kOk) << filter;
    EXPECT_EQ(m.landmarks_mapped, static_cast<int>(s.sim.landmarks.size())) << filter;
    total += m.landmark_rmse_m.value_or(1e9);
  }
  return total / seeds;
}

// FastSLAM on seed-slam as shipped, landmark RMSE over seeds 1..12 (mm):
//   ekf 6.2; fastslam1 with 300 / 1000 / 3000 particles 17.3 / 11.3 / 10.6;
//   fastslam2 14.6 / 9.8 / 10.5 (over seeds 1..20: ekf 6.7; fastslam1 100 / 300 / 1000 /
//   3000: 19.7 / 18.0 / 11.5 / 11.2; fastslam2 17.5 / 14.0 / 10.0 / 9.9).
// Beyond about 1000 particles FastSLAM's error stays near 1.6 times the EKF's: resampling
// leaves one ancestor for the early part of the loop (path degeneracy: Bailey, Nieto, Nebot,
// ICRA 2006), so its map is close to one sample of the posterior rather than the posterior
// mean, and a sample's error is about sqrt(2) times the mean's.
constexpr int kSeedSlamSeeds = 12;

TEST(FastSlamSeedSlam, LandmarkErrorsAreComparableToTheEkfs) {
  SLAMLAB_SKIP_UNDER_SANITIZERS();
  // Where FastSLAM is exact (motion noise negligible, so every particle's path is the true
  // one and the landmark EKFs are the whole story) its map equals the EKF's.
  Scenario exact = load("seed-slam.json");
  exact.sim.robot.control_noise_cov *= 1e-4;
  exact.sim.robot.process_noise_cov *= 1e-4;
  const double ekf_exact = mean_landmark_rmse(exact, "ekf", 1, 3);
  for (const std::string name : {"fastslam1", "fastslam2"}) {
    const double fs = mean_landmark_rmse(exact, name, 30, 3);
    EXPECT_NEAR(fs, ekf_exact, 0.15 * ekf_exact) << name;
    std::cout << "[ measured ] seed-slam, motion noise x0.01, 3 seeds: " << name
              << " (30 particles) " << fs << " m, ekf " << ekf_exact << " m landmark RMSE\n";
  }
  // As shipped: within twice the EKF's error with 1000 particles (the sqrt(2) of a sample
  // and some more lost to degeneracy), each version on its own.
  const Scenario s = load("seed-slam.json");
  const double ekf = mean_landmark_rmse(s, "ekf", 1, kSeedSlamSeeds);
  for (const std::string name : {"fastslam1", "fastslam2"}) {
    const double fs = mean_landmark_rmse(s, name, 1000, kSeedSlamSeeds);
    EXPECT_LT(fs, 2.0 * ekf) << name;
    std::cout << "[ measured ] seed-slam, " << kSeedSlamSeeds << " seeds: " << name
              << " (1000 particles) " << fs << " m, ekf " << ekf << " m landmark RMSE\n";
  }
}

TEST(FastSlamSeedSlam, FastSlam2NeedsFewerParticlesThanFastSlam1) {
  SLAMLAB_SKIP_UNDER_SANITIZERS();
  // FastSLAM 2.0's proposal puts its particles where the sightings say (Montemerlo et al.
  // 2003), so fewer are wasted. On seed-slam as shipped: 2.0 with 300 particles beats 1.0
  // with 300, and 2.0 with 1000 beats 1.0 with three times as many.
  {
    const Scenario s = load("seed-slam.json");
    const double fs1_300 = mean_landmark_rmse(s, "fastslam1", 300, kSeedSlamSeeds);
    const double fs1_3000 = mean_landmark_rmse(s, "fastslam1", 3000, kSeedSlamSeeds);
    const double fs2_300 = mean_landmark_rmse(s, "fastslam2", 300, kSeedSlamSeeds);
    const double fs2_1000 = mean_landmark_rmse(s, "fastslam2", 1000, kSeedSlamSeeds);
    std::cout << "[ measured ] seed-slam, mean landmark RMSE over " << kSeedSlamSeeds
              << " seeds: fastslam1 300 particles " << fs1_300 << " m, 3000 particles " << fs1_3000
              << " m; fastslam2 300 particles " << fs2_300 << " m, 1000 particles " << fs2_1000
              << " m\n";
    EXPECT_LT(fs2_300, 0.9 * fs1_300);
    EXPECT_LT(fs2_1000, fs1_3000);
  }
  // The advantage grows with the motion noise: with odometry noise ten times the file's,
  // 2.0 with 30 particles beats 1.0 with 30 and with 100 (12 seeds: fastslam1 30 / 100
  // particles 0.069 / 0.051 m, fastslam2 30 particles 0.036 m).
  Scenario s = load("seed-slam.json");
  s.sim.robot.control_noise_cov *= 100.0;
  const double fs1_30 = mean_landmark_rmse(s, "fastslam1", 30, kSeedSlamSeeds);
  const double fs1_100 = mean_landmark_rmse(s, "fastslam1", 100, kSeedSlamSeeds);
  const double fs2_30 = mean_landmark_rmse(s, "fastslam2", 30, kSeedSlamSeeds);
  std::cout << "[ measured ] seed-slam, odometry noise x10, mean landmark RMSE over "
            << kSeedSlamSeeds << " seeds: fastslam1 30 particles " << fs1_30 << " m, 100 particles "
            << fs1_100 << " m; fastslam2 30 particles " << fs2_30 << " m\n";
  EXPECT_LT(fs2_30, fs1_30);
  EXPECT_LT(fs2_30, fs1_100);
}

TEST(FastSlamSeedSlam, PerParticleNearestNeighbourMapsTheSeedLandmarks) {
  const Scenario s = load("seed-slam.json");
  const SimulatedRun run = simulate(s.sim);
  for (AssociationMethod method : {AssociationMethod::kNearest, AssociationMethod::kJcbb}) {
    const FilterMetrics m = run_one(s, run, "fastslam2", 50, 1, method);
    SCOPED_TRACE(association_method_name(method));
    ASSERT_EQ(m.status, TrackStatus::kOk);
    EXPECT_EQ(m.landmarks_mapped, static_cast<int>(s.sim.landmarks.size()));
    ASSERT_TRUE(m.landmark_rmse_m.has_value());
    EXPECT_LT(*m.landmark_rmse_m, 0.03);
    std::cout << "[ measured ] seed-slam fastslam2 " << association_method_name(method)
              << " (50 particles): landmark RMSE " << *m.landmark_rmse_m << " m\n";
  }
}

// A particle filter's random stream follows its name, not its place in the list: running it
// alone, or after others, or in another order, gives the same track bit for bit.
TEST(ParticleFilterRuns, AFilterGivesTheSameTrackWhicheverFiltersRunBesideIt) {
  for (const auto& [file, filters] : {std::pair<std::string, std::vector<std::string>>{
                                          "seed-localization.json", {"ekf", "ukf", "pf"}},
                                      {"seed-slam.json", {"fastslam2", "ekf", "fastslam1"}}}) {
    SCOPED_TRACE(file);
    Scenario s = load(file);
    s.sim.estimators.particles.count = 50;
    const SimulatedRun run = simulate(s.sim);
    FilterRunOptions options;
    options.problem = s.problem;
    options.filters = filters;
    const RunRecord together = run_filters(s.sim, run, options);
    for (std::size_t f = 0; f < filters.size(); ++f) {
      if (filters[f] == "ekf" || filters[f] == "ukf") continue;
      options.filters = {filters[f]};
      const RunRecord alone = run_filters(s.sim, run, options);
      SCOPED_TRACE(filters[f]);
      ASSERT_EQ(alone.filters.size(), 1u);
      const FilterTrack& a = alone.filters[0];
      const FilterTrack& t = together.filters[f];
      ASSERT_EQ(a.mean.size(), t.mean.size());
      bool identical = true;
      for (std::size_t k = 0; k < a.mean.size(); ++k)
        identical = identical && a.mean[k] == t.mean[k];
      EXPECT_TRUE(identical);
    }
  }
}

TEST(ParticleFilterSeedLocalization, MonteCarloNeesIsInTheChiSquareBand) {
  SLAMLAB_SKIP_UNDER_SANITIZERS();
  const Scenario s = load("seed-localization.json");
  constexpr int kRuns = 50;
  constexpr int kParticles = 500;
  std::vector<std::vector<FilterMetrics>> all;
  for (int i = 0; i < kRuns; ++i) {
    Scenario si = s;
    si.sim.seed = static_cast<std::uint64_t>(i + 1);
    all.push_back({run_one(si, simulate(si.sim), "pf", kParticles, 1000 + i)});
  }
  const std::vector<MonteCarloFilterSummary> summary = summarize_monte_carlo(all);
  ASSERT_EQ(summary.size(), 1u);
  const ChiSquareBand band = chi_square_band(3, kRuns);
  ASSERT_TRUE(summary[0].anees.has_value());
  EXPECT_EQ(summary[0].diverged, 0);
  // The runs are independent, the steps of a run are not: the mean of the per-run ANEES
  // against 3 with its standard error across runs (3.29 sigma, two-sided 0.1 %), not a
  // chi-square band that would take every step as independent. With 500 particles the
  // filter is slightly overconfident (mean 3.22 +- 0.05 on these seeds), so 10 % of 3 is
  // allowed beside the statistical margin.
  double mean = 0.0, sq = 0.0;
  for (const auto& run : all) mean += *run[0].anees / kRuns;
  for (const auto& run : all) sq += (*run[0].anees - mean) * (*run[0].anees - mean);
  const double se = std::sqrt(sq / (kRuns - 1) / kRuns);
  EXPECT_LE(std::fabs(mean - 3.0), 0.3 + 3.29 * se)
      << "mean per-run ANEES " << mean << " +- " << se;
  std::cout << "[ measured ] pf " << kParticles << " particles: ANEES " << *summary[0].anees
            << " over " << kRuns << " runs, band [" << band.lower << ", " << band.upper
            << "], steps in band " << summary[0].steps_in_band.value_or(-1) << ", position RMSE "
            << summary[0].position_rmse_m.mean << " m\n";
}

TEST(ParticleRecord, ParticlesAreKeptAtSnapshotStepsAndSurviveRunJson) {
  Scenario s = load("seed-localization.json");
  s.sim.duration_s = 3.0;
  const SimulatedRun run = simulate(s.sim);
  FilterRunOptions options;
  options.problem = s.problem;
  options.filters = {"ekf"};
  RunRecord record = run_filters(s.sim, run, options);
  EstimatorSetup setup = estimator_setup(s.sim, s.problem, s.unscented);
  setup.particles.count = 1500;  // above the recorded maximum: subsampled
  std::unique_ptr<Estimator> pf = make_estimator("pf", setup);
  FilterTrack track;
  track.name = "pf";
  feed_estimator(pf.get(), record, false, 10, &track);
  record.filters.push_back(track);
  const int steps = record.step_count();
  ASSERT_EQ(record.filters[0].samples.size(), 0u);  // the EKF has none
  ASSERT_EQ(static_cast<int>(track.samples.size()),
            (steps - 1) / 10 + 1 + ((steps - 1) % 10 ? 1 : 0));
  for (const SampleSnapshot& snap : track.samples) {
    EXPECT_TRUE(snap.step % 10 == 0 || snap.step == steps - 1);
    EXPECT_EQ(static_cast<int>(snap.samples.size()), kMaxRecordedSamples);
    EXPECT_NEAR(sum(snap.samples), 1.0, 1e-12);
  }
  EXPECT_EQ(samples_at(track, 15)->step, 10);
  EXPECT_EQ(samples_at(track, 20)->step, 20);
  const RunRecord back = record_from_json(record_to_json(record), "run.json");
  ASSERT_EQ(back.filters.size(), 2u);
  EXPECT_TRUE(back.filters[0].samples.empty());
  ASSERT_EQ(back.filters[1].samples.size(), track.samples.size());
  for (std::size_t i = 0; i < track.samples.size(); ++i) {
    EXPECT_EQ(back.filters[1].samples[i].step, track.samples[i].step);
    ASSERT_EQ(back.filters[1].samples[i].samples.size(), track.samples[i].samples.size());
    for (std::size_t j = 0; j < track.samples[i].samples.size(); j += 97) {
      EXPECT_LT(
          (back.filters[1].samples[i].samples[j].pose - track.samples[i].samples[j].pose).norm(),
          1e-12);
      EXPECT_NEAR(back.filters[1].samples[i].samples[j].weight, track.samples[i].samples[j].weight,
                  1e-15);
    }
  }
}

}  // namespace
}  // namespace slamlab
