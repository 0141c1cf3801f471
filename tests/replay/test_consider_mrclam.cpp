// Schmidt consider parameters of known-map localization (src/core/consider.hpp): the
// Jacobian against finite differences, the EKF with the consider block against the joint
// filter over (pose, consider parameters) whose consider part is frozen (gain rows zero,
// Joseph form), and the shipped MRCLAM defaults on the cut of robot 3 (NIS and NEES).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "core/angles.hpp"
#include "core/consider.hpp"
#include "core/ekf.hpp"
#include "core/motion_model.hpp"
#include "core/range_bearing.hpp"
#include "record/run_loop.hpp"
#include "replay/mrclam.hpp"
#include "replay/replay.hpp"

namespace {

using namespace slamlab;

TEST(ConsiderBlock, JacobianMatchesFiniteDifferences) {
  const Pose2 pose(0.3, -0.7, 0.9);
  const Eigen::Vector2d landmark(2.1, 1.4);
  const Eigen::Matrix<double, 2, 4> J = ConsiderBlock::jacobian(pose, landmark);
  // z(c) = h(pose, landmark + c.head(2)) + c.tail(2).
  auto z = [&](const Eigen::Vector4d& c) {
    Eigen::Vector2d v = observe_landmark(pose, landmark + c.head<2>());
    return Eigen::Vector2d(v(0) + c(2), wrap_angle(v(1) + c(3)));
  };
  const double h = 1e-6;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector4d e = Eigen::Vector4d::Zero();
    e(k) = h;
    const Eigen::Vector2d d = z(e) - z(-e);
    const Eigen::Vector2d numeric(d(0) / (2 * h), wrap_angle(d(1)) / (2 * h));
    EXPECT_NEAR((J.col(k) - numeric).norm(), 0.0, 1e-8) << "column " << k;
  }
}

// The joint filter over (pose, c) with the consider gain rows set to zero, in Joseph form
// (valid for any gain), so it shares no update formula with the Schmidt block.
struct JointFilter {
  Eigen::Vector3d x;
  Eigen::MatrixXd P;  // 3 + 4 n
  std::vector<Eigen::Vector2d> map;
  double tau_s;

  void predict(const Control& u, double dt_s, const Eigen::Matrix2d& M) {
    Eigen::Matrix3d G;
    Eigen::Matrix<double, 3, 2> V;
    x = motion_step(x, u, dt_s, &G, &V);
    const Eigen::Index n = P.rows();
    Eigen::MatrixXd F = Eigen::MatrixXd::Identity(n, n);
    F.topLeftCorner<3, 3>() = G;
    const double a = std::exp(-dt_s / tau_s);
    Eigen::MatrixXd Qn = Eigen::MatrixXd::Zero(n, n);
    Qn.topLeftCorner<3, 3>() = V * M * V.transpose();
    for (Eigen::Index j = 0; j < (n - 3) / 4; ++j) {
      for (int b : {2, 3}) {
        const Eigen::Index i = 3 + 4 * j + b;
        F(i, i) = a;
        Qn(i, i) = (1 - a * a) * P(i, i);  // stationary: the prior variance is kept
      }
    }
    P = F * P * F.transpose() + Qn;
  }

  void update(const Scan& scan, const Eigen::Matrix2d& R) {
    const Eigen::Index n = P.rows(), m = 2 * static_cast<Eigen::Index>(scan.size());
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, n), Rm = Eigen::MatrixXd::Zero(m, m);
    Eigen::VectorXd nu(m);
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const auto r = static_cast<Eigen::Index>(2 * i);
      const auto j = static_cast<std::size_t>(scan[i].landmark_id - 1);
      Eigen::Matrix<double, 2, 3> Jp;
      const Eigen::Vector2d z_hat = observe_landmark(x, map[j], &Jp);
      H.block<2, 3>(r, 0) = Jp;
      H.block<2, 4>(r, 3 + 4 * static_cast<Eigen::Index>(j)) = ConsiderBlock::jacobian(x, map[j]);
      Rm.block<2, 2>(r, r) = R;
      nu(r) = scan[i].range_m - z_hat(0);
      nu(r + 1) = angle_diff(scan[i].bearing_rad, z_hat(1));
    }
    const Eigen::MatrixXd S = H * P * H.transpose() + Rm;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, m);
    K.topRows<3>() = (P * H.transpose()).topRows<3>() * S.inverse();
    const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(n, n) - K * H;
    P = IKH * P * IKH.transpose() + K * Rm * K.transpose();
    x += K.topRows<3>() * nu;
    x(2) = wrap_angle(x(2));
  }
};

TEST(ConsiderBlock, EkfEqualsJointUpdateWithConsiderBlockFrozen) {
  EstimatorSetup setup;
  setup.problem = Problem::kLocalization;
  setup.initial_pose = Pose2(0.1, 0.2, 0.3);
  setup.initial_cov = Eigen::Vector3d(0.02, 0.03, 0.01).asDiagonal();
  setup.noise.control_cov = Eigen::Vector2d(0.01, 0.02).asDiagonal();
  setup.noise.sensor_cov = Eigen::Vector2d(0.04, 0.003).asDiagonal();  // not the white one
  setup.known_map = {{1, 3.0, 1.0, 0}, {2, 1.0, 4.0, 0}, {3, -2.0, 2.5, 0}};
  setup.consider.landmark_position_std_m = 0.05;
  setup.consider.range_bias_std_m = 0.08;
  setup.consider.bearing_bias_std_rad = 0.02;
  setup.consider.bias_correlation_time_s = 1.5;
  setup.consider.white_range_std_m = 0.03;
  setup.consider.white_bearing_std_rad = 0.01;
  ExtendedKalmanFilter ekf(setup);
  ASSERT_NE(ekf.consider(), nullptr);

  JointFilter joint;
  joint.x = setup.initial_pose;
  joint.tau_s = setup.consider.bias_correlation_time_s;
  for (const Landmark& l : setup.known_map) joint.map.emplace_back(l.x_m, l.y_m);
  joint.P = Eigen::MatrixXd::Zero(15, 15);
  joint.P.topLeftCorner<3, 3>() = setup.initial_cov;
  for (int j = 0; j < 3; ++j)
    joint.P.block<4, 4>(3 + 4 * j, 3 + 4 * j) =
        Eigen::Vector4d(0.05 * 0.05, 0.05 * 0.05, 0.08 * 0.08, 0.02 * 0.02).asDiagonal();
  const Eigen::Matrix2d R_white = Eigen::Vector2d(0.03 * 0.03, 0.01 * 0.01).asDiagonal();

  // Landmark 1 twice in one scan, then 1 and 2, then 3 alone, then 1 again (its bias
  // correlated with the pose from the first scans).
  const std::vector<Scan> scans{{{1, 2.9, 0.1, 0}, {1, 2.95, 0.12, 0}},
                                {{1, 2.8, 0.05, 0}, {2, 3.7, 1.1, 0}},
                                {{3, 2.9, 2.0, 0}},
                                {{1, 2.7, -0.2, 0}}};
  const Control u{0.4, 0.2};
  for (const Scan& scan : scans) {
    ASSERT_TRUE(ekf.predict(u, 0.3));
    joint.predict(u, 0.3, setup.noise.control_cov);
    ASSERT_TRUE(ekf.update(scan));
    joint.update(scan, R_white);
    EXPECT_LT((ekf.pose_mean() - joint.x).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((ekf.pose_covariance() - joint.P.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((ekf.consider()->cross_cov() - joint.P.topRightCorner(3, 12)).cwiseAbs().maxCoeff(),
              1e-12);
    // The innovation covariance reported is the joint one.
    ASSERT_EQ(ekf.last_innovation().dof(), 2 * static_cast<int>(scan.size()));
  }
  // Not trivially equal: the consider block changed the pose covariance.
  setup.consider = ConsiderParams{};
  setup.noise.sensor_cov = R_white;
  ExtendedKalmanFilter plain(setup);
  for (const Scan& scan : scans) {
    ASSERT_TRUE(plain.predict(u, 0.3));
    ASSERT_TRUE(plain.update(scan));
  }
  EXPECT_GT((plain.pose_covariance() - ekf.pose_covariance()).norm(),
            0.05 * ekf.pose_covariance().norm());
}

// NEES and NIS of one track of a replay: the share of steps whose pose NEES is at or
// below the chi-square(3) 95 % bound, and the mean NIS over the update steps against the
// mean dof a consistent filter gives.
struct Consistency {
  double nees_below_bound = 0.0;
  double anees = 0.0;
  double anis_over_expected = 0.0;
};
Consistency consistency(const RunRecord& r, const FilterTrack& t) {
  Consistency c;
  int below = 0, steps = 0;
  for (std::size_t k = 0; k < t.mean.size(); ++k) {
    Eigen::Vector3d e = t.mean[k] - r.true_pose[k];
    e(2) = wrap_angle(e(2));
    const double nees = e.dot(t.pose_cov[k].ldlt().solve(e));
    c.anees += nees;
    below += nees <= 7.814727903251178;
    ++steps;
  }
  c.anees /= steps;
  c.nees_below_bound = static_cast<double>(below) / steps;
  double nis = 0.0, dof = 0.0;
  for (std::size_t k = 0; k < t.nis.size(); ++k) {
    if (t.nis_dof[k] == 0) continue;
    nis += t.nis[k];
    dof += t.nis_dof[k];
  }
  c.anis_over_expected = nis / dof;
  return c;
}

// Robot 3's first 80 s with the pooled fit of dataset 6 with consider parameters (`slamlab
// fit mrclam DIR --robot all --consider`, 3 significant digits) against the same fit with
// the white std inflated instead (the shipped defaults): the pose stays consistent (ANEES
// in 1-6, at least 85 % of steps below the bound) and the NIS moves towards its dof.
TEST(ConsiderMrclamCut, ConsiderParametersAgainstInflatedWhiteNoise) {
  const ReplayInput in = read_mrclam(SLAMLAB_TEST_DATA_DIR "/mrclam_cut", 3);
  MrclamNoiseDefaults with = mrclam_noise_defaults();
  with.consider.range_bias_std_m = 0.0468;
  with.consider.bearing_bias_std_rad = 0.00605;
  with.consider.white_range_std_m = 0.0218;
  with.consider.white_bearing_std_rad = 0.00494;
  with.consider.bias_correlation_time_s = 47.6;
  std::vector<Consistency> result;
  for (const MrclamNoiseDefaults& n : {with, mrclam_noise_defaults()}) {
    ReplayOptions o = mrclam_replay_options(Problem::kLocalization, n);
    o.dead_reckoning = false;
    RunLoopOptions loop;
    loop.estimators = o.estimators();
    const RunRecord r = run_estimators(replay_inputs(in, o), loop);
    ASSERT_EQ(r.filters.size(), 2u);
    for (const FilterTrack& t : r.filters) {
      ASSERT_EQ(t.status, TrackStatus::kOk) << t.name;
      result.push_back(consistency(r, t));
      std::printf("%s consider %d: anees %.3f, nees below bound %.3f, anis / dof %.3f\n",
                  t.name.c_str(), n.consider.enabled(), result.back().anees,
                  result.back().nees_below_bound, result.back().anis_over_expected);
    }
  }
  for (int f = 0; f < 2; ++f) {
    const Consistency& c = result[static_cast<std::size_t>(f)];
    const Consistency& inflated = result[static_cast<std::size_t>(2 + f)];
    // The innovations are closer to what S says (measured 0.45 against 0.08), still below
    // it: the part of the persistent error that different landmarks share is not modelled.
    EXPECT_GT(c.anis_over_expected, 4.0 * inflated.anis_over_expected) << f;
    EXPECT_GT(c.anis_over_expected, 0.3) << f;
    EXPECT_LT(c.anis_over_expected, 1.3) << f;
    EXPECT_GE(c.nees_below_bound, 0.85) << f;
    EXPECT_GT(c.anees, 1.0) << f;
    EXPECT_LT(c.anees, 6.0) << f;
  }
}

}  // namespace
