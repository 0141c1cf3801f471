// EKF and UKF through their public interfaces, against closed forms and a dense textbook
// EKF: the shared Kalman update (GaussianState), predictions that are exactly linear, the
// sparse EKF-SLAM update against the dense one, landmark initialization with its full
// cross covariance, a nearly linear case where EKF and UKF must agree, driving across
// theta = +-pi, and divergence reported as a Status.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/angles.hpp"
#include "core/ekf.hpp"
#include "core/estimator.hpp"
#include "core/gaussian_state.hpp"
#include "core/motion_model.hpp"
#include "core/random.hpp"
#include "core/range_bearing.hpp"
#include "core/ukf.hpp"
#include "metrics/metrics.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"
#include "support/numeric_jacobian.hpp"
#include "support/random_matrices.hpp"

namespace slamlab {
namespace {

using testing::matrices_near;
using testing::random_matrix;

// SPD with entries of order `scale`, well conditioned enough for 1e-12 comparisons.
Eigen::MatrixXd random_spd(int n, double scale, RandomStream* rng) {
  const Eigen::MatrixXd a = random_matrix(n, n, rng);
  return scale * (a * a.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n));
}

Eigen::Matrix2d diag2(double a, double b) { return Eigen::Vector2d(a, b).asDiagonal(); }
Eigen::Matrix3d diag3(double a, double b, double c) {
  return Eigen::Vector3d(a, b, c).asDiagonal();
}

Sighting sighting(int id, const Pose2& pose, const Eigen::Vector2d& landmark,
                  const Eigen::Vector2d& noise = Eigen::Vector2d::Zero()) {
  const Eigen::Vector2d z = observe_landmark(pose, landmark);
  return Sighting{id, z(0) + noise(0), wrap_angle(z(1) + noise(1)), 0};
}

// A GaussianState holding exactly the given full mean and covariance (3 + 2k states).
GaussianState state_from(const Eigen::VectorXd& mean, const Eigen::MatrixXd& P) {
  std::vector<int> ids;
  for (int k = 3; k < mean.size(); k += 2) ids.push_back(100 + k);
  return GaussianState(mean, P, ids);
}

std::vector<int> all_states(int n) {
  std::vector<int> idx(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) idx[static_cast<std::size_t>(i)] = i;
  return idx;
}

Eigen::MatrixXd full_cov(const GaussianState& s) {
  Eigen::MatrixXd P(s.dim(), s.dim());
  for (int i = 0; i < s.dim(); ++i)
    for (int j = 0; j < s.dim(); ++j) P(i, j) = s.cov(i, j);
  return P;
}

// ---------------------------------------------------------------------------------------
// The reference: a dense textbook EKF (Probabilistic Robotics, Tables 7.2 and 10.1) over the
// full state, with the batch update of all sightings of a scan and the Joseph form. Slow and
// obvious on purpose; the production EKF must give the same numbers.

class ReferenceDenseEkf {
 public:
  explicit ReferenceDenseEkf(const EstimatorSetup& setup) : setup_(setup) {
    x_ = setup.initial_pose;
    x_(2) = wrap_angle(x_(2));
    P_ = setup.initial_cov;
  }

  void predict(const Control& u, double dt_s) {
    Eigen::Matrix3d J_f_pose;
    Eigen::Matrix<double, 3, 2> J_f_u;
    const Pose2 next = motion_step(x_.head<3>(), u, dt_s, &J_f_pose, &J_f_u);
    Eigen::MatrixXd F = Eigen::MatrixXd::Identity(x_.size(), x_.size());
    F.topLeftCorner<3, 3>() = J_f_pose;
    P_ = F * P_ * F.transpose();
    P_.topLeftCorner<3, 3>() +=
        J_f_u * setup_.noise.control_cov * J_f_u.transpose() + setup_.noise.process_cov;
    x_.head<3>() = next;
  }

  void update(const Scan& scan) {
    std::vector<const Sighting*> used, fresh;
    std::vector<Eigen::Vector2d> known;
    for (const Sighting& o : scan) {
      if (setup_.problem == Problem::kLocalization) {
        for (const Landmark& l : setup_.known_map) {
          if (l.id == o.landmark_id) {
            used.push_back(&o);
            known.emplace_back(l.x_m, l.y_m);
          }
        }
      } else if (index_of(o.landmark_id) >= 0) {
        used.push_back(&o);
        known.emplace_back();
      } else {
        bool already = false;
        for (const Sighting* f : fresh) already = already || f->landmark_id == o.landmark_id;
        if (!already) fresh.push_back(&o);
      }
    }
    const auto n = x_.size();
    const auto m = static_cast<Eigen::Index>(2 * used.size());
    if (m > 0) {
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, n);  // dense over the whole state
      Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(m, m);
      Eigen::VectorXd nu(m);
      for (std::size_t i = 0; i < used.size(); ++i) {
        const auto r = static_cast<Eigen::Index>(2 * i);
        const int k = setup_.problem == Problem::kSlam ? index_of(used[i]->landmark_id) : -1;
        const Eigen::Vector2d landmark = k >= 0 ? Eigen::Vector2d(x_.segment<2>(k)) : known[i];
        Eigen::Matrix<double, 2, 3> J_z_pose;
        Eigen::Matrix2d J_z_landmark;
        const Eigen::Vector2d z_hat =
            observe_landmark(x_.head<3>(), landmark, &J_z_pose, &J_z_landmark);
        H.block<2, 3>(r, 0) = J_z_pose;
        if (k >= 0) H.block<2, 2>(r, k) = J_z_landmark;
        Q.block<2, 2>(r, r) = setup_.noise.sensor_cov;
        nu(r) = used[i]->range_m - z_hat(0);
        nu(r + 1) = angle_diff(used[i]->bearing_rad, z_hat(1));
      }
      const Eigen::MatrixXd S = H * P_ * H.transpose() + Q;
      const Eigen::MatrixXd K = P_ * H.transpose() * S.inverse();
      x_ += K * nu;
      x_(2) = wrap_angle(x_(2));
      const Eigen::MatrixXd I_KH = Eigen::MatrixXd::Identity(n, n) - K * H;
      P_ = I_KH * P_ * I_KH.transpose() + K * Q * K.transpose();
    }
    for (const Sighting* o : fresh)
      add(o->landmark_id, Eigen::Vector2d(o->range_m, o->bearing_rad));
  }

  Pose2 pose() const { return x_.head<3>(); }
  Eigen::Matrix3d pose_cov() const { return P_.topLeftCorner<3, 3>(); }
  const Eigen::VectorXd& mean() const { return x_; }
  const Eigen::MatrixXd& cov() const { return P_; }
  int index_of(int id) const {
    for (std::size_t i = 0; i < ids_.size(); ++i)
      if (ids_[i] == id) return 3 + 2 * static_cast<int>(i);
    return -1;
  }

 private:
  void add(int id, const Eigen::Vector2d& z) {
    Eigen::Matrix<double, 2, 3> J_m_pose;
    Eigen::Matrix2d J_m_z;
    const Eigen::Vector2d m = landmark_from_sighting(x_.head<3>(), z, &J_m_pose, &J_m_z);
    const auto n = x_.size();
    Eigen::MatrixXd P(n + 2, n + 2);
    P.topLeftCorner(n, n) = P_;
    P.block(n, 0, 2, n) = J_m_pose * P_.topRows(3);
    P.block(0, n, n, 2) = P.block(n, 0, 2, n).transpose();
    P.block<2, 2>(n, n) = J_m_pose * P_.topLeftCorner<3, 3>() * J_m_pose.transpose() +
                          J_m_z * setup_.noise.sensor_cov * J_m_z.transpose();
    P_ = P;
    x_.conservativeResize(n + 2);
    x_.tail<2>() = m;
    ids_.push_back(id);
  }

  EstimatorSetup setup_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  std::vector<int> ids_;
};

// ---------------------------------------------------------------------------------------
// GaussianState: storage and the shared Kalman update

TEST(GaussianState, StoresTheFullCovarianceOfPoseAndLandmarks) {
  RandomStream rng(1, 1);
  const Eigen::VectorXd mean = random_matrix(9, 1, &rng);
  const Eigen::MatrixXd P = random_spd(9, 1.0, &rng);
  const GaussianState s = state_from(mean, P);
  ASSERT_EQ(s.dim(), 9);
  ASSERT_EQ(s.landmark_count(), 3);
  EXPECT_TRUE(matrices_near(full_cov(s), P, 1e-15));
  EXPECT_TRUE(matrices_near(s.pose_cov(), P.topLeftCorner<3, 3>(), 1e-15));
  EXPECT_TRUE(matrices_near(s.landmark_cov(1), P.block<2, 2>(5, 5), 1e-15));
  EXPECT_TRUE(matrices_near(s.columns({0, 6, 4}), P(Eigen::all, std::vector<int>{0, 6, 4}), 1e-15));
  const std::vector<int> idx{7, 1, 3};
  EXPECT_TRUE(matrices_near(s.block(idx), P(idx, idx), 1e-15));
  EXPECT_EQ(s.slot_of(105), 1);
  EXPECT_EQ(s.slot_of(42), -1);
  EXPECT_EQ(s.id_at(2), 107);
}

// The shared update x += C S^-1 nu, P -= C S^-1 C^T against the textbook gain and Joseph
// form, with C = P H^T and S = H P H^T + R, for dense and for EKF-like sparse H.
void expect_update_matches_joseph(int landmarks, bool sparse_h, std::uint64_t seed) {
  RandomStream rng(seed, 2);
  const int n = 3 + 2 * landmarks;
  const int m = sparse_h ? 2 : 4;
  Eigen::VectorXd x = random_matrix(n, 1, &rng);
  x(2) = 0.3;  // far from +-pi: the test is about the covariance algebra
  const Eigen::MatrixXd P = random_spd(n, 1.0, &rng);
  Eigen::MatrixXd H = random_matrix(m, n, &rng);
  if (sparse_h) {  // robot and the last landmark only, as one EKF sighting
    H.middleCols(3, n - 5).setZero();
  }
  const Eigen::MatrixXd R = random_spd(m, 0.5, &rng);
  const Eigen::VectorXd nu = 0.1 * random_matrix(m, 1, &rng);

  GaussianState s = state_from(x, P);
  const Eigen::MatrixXd S = H * P * H.transpose() + R;
  ASSERT_TRUE(s.update(all_states(n), H, S, nu));

  const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
  Eigen::VectorXd x_expected = x + K * nu;
  x_expected(2) = wrap_angle(x_expected(2));
  const Eigen::MatrixXd I_KH = Eigen::MatrixXd::Identity(n, n) - K * H;
  const Eigen::MatrixXd P_expected = I_KH * P * I_KH.transpose() + K * R * K.transpose();

  EXPECT_TRUE(matrices_near(s.mean(), x_expected, 1e-12));
  EXPECT_TRUE(matrices_near(full_cov(s), P_expected, 1e-12));
  // Exactly symmetric by construction, whichever triangle is read.
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) EXPECT_EQ(s.cov(i, j), s.cov(j, i));
}

TEST(GaussianState, UpdateEqualsTextbookJosephUpdateDenseH) {
  for (int landmarks : {0, 1, 3, 6}) {
    SCOPED_TRACE("landmarks = " + std::to_string(landmarks));
    expect_update_matches_joseph(landmarks, false, 10 + static_cast<std::uint64_t>(landmarks));
  }
}

TEST(GaussianState, UpdateEqualsTextbookJosephUpdateSparseH) {
  for (int landmarks : {1, 3, 6}) {
    SCOPED_TRACE("landmarks = " + std::to_string(landmarks));
    expect_update_matches_joseph(landmarks, true, 20 + static_cast<std::uint64_t>(landmarks));
  }
}

// From 600 states the dense downdate splits the triangle in two parts of equal work, one per
// thread: a rank-30 update (15 sightings) there equals P - C S^-1 C^T, and one thread gives
// the same bits as two.
TEST(GaussianState, LargeDenseUpdateEqualsTheTextbookAndIsTheSameOnOneThreadOrTwo) {
  RandomStream rng(31, 2);
  const int landmarks = 320;  // 643 states
  const int n = 3 + 2 * landmarks;
  Eigen::VectorXd x = random_matrix(n, 1, &rng);
  x(2) = 0.3;
  const Eigen::MatrixXd P = random_spd(n, 1.0, &rng);
  std::vector<int> idx{0, 1, 2};
  for (int k = 0; k < 15; ++k) {
    const int state = GaussianState::index_of_slot(20 * k + 3);
    idx.push_back(state);
    idx.push_back(state + 1);
  }
  const auto d = static_cast<Eigen::Index>(idx.size());
  const Eigen::MatrixXd H = random_matrix(30, static_cast<int>(d), &rng);
  const Eigen::MatrixXd R = random_spd(30, 0.5, &rng);
  const Eigen::VectorXd nu = 0.1 * random_matrix(30, 1, &rng);
  Eigen::MatrixXd H_full = Eigen::MatrixXd::Zero(30, n);
  for (Eigen::Index c = 0; c < d; ++c) H_full.col(idx[static_cast<std::size_t>(c)]) = H.col(c);
  const Eigen::MatrixXd C = P * H_full.transpose();
  const Eigen::MatrixXd S = H_full * C + R;

  GaussianState one = state_from(x, P), two = state_from(x, P);
  GaussianState::Compression off;
  off.min_dim = 1 << 30;
  one.set_compression(off);
  two.set_compression(off);
  one.set_threads(1);
  two.set_threads(2);
  ASSERT_TRUE(one.update(idx, H, S, nu));
  ASSERT_TRUE(two.update(idx, H, S, nu));

  Eigen::VectorXd x_expected = x + C * S.llt().solve(nu);
  x_expected(2) = wrap_angle(x_expected(2));
  const Eigen::MatrixXd P_expected = P - C * S.llt().solve(C.transpose());
  EXPECT_TRUE(matrices_near(one.mean(), x_expected, 1e-12));
  const Eigen::MatrixXd P_one = full_cov(one);
  EXPECT_TRUE(matrices_near(P_one, P_expected, 1e-12));
  EXPECT_EQ(P_one, full_cov(two));
  EXPECT_EQ(one.mean(), two.mean());
}

TEST(GaussianState, UpdateRefusesAnIndefiniteSAndChangesNothing) {
  RandomStream rng(3, 3);
  const Eigen::VectorXd x = random_matrix(5, 1, &rng);
  const Eigen::MatrixXd P = random_spd(5, 1.0, &rng);
  GaussianState s = state_from(x, P);
  const Eigen::MatrixXd before = full_cov(s);
  const Eigen::MatrixXd H = random_matrix(2, 5, &rng);
  const Status st =
      s.update(all_states(5), H, -Eigen::Matrix2d::Identity(), Eigen::Vector2d(0.1, 0.1));
  EXPECT_FALSE(st);
  EXPECT_NE(st.reason().find("positive definite"), std::string::npos) << st.reason();
  EXPECT_EQ(Eigen::VectorXd(s.mean()), x);
  EXPECT_TRUE(matrices_near(full_cov(s), before, 0.0));
}

TEST(GaussianState, PredictReplacesThePoseAndCarriesTheCrossCovariance) {
  RandomStream rng(4, 4);
  const Eigen::VectorXd x = random_matrix(7, 1, &rng);
  const Eigen::MatrixXd P = random_spd(7, 1.0, &rng);
  GaussianState s = state_from(x, P);
  const Eigen::Matrix3d G = random_matrix(3, 3, &rng);
  const Eigen::Matrix3d P_rr = random_spd(3, 1.0, &rng);
  const Pose2 pose(1.0, 2.0, kPi + 0.5);  // wrapped on the way in
  s.predict(pose, P_rr, G);
  Eigen::MatrixXd expected = P;
  expected.topLeftCorner<3, 3>() = P_rr;
  expected.bottomLeftCorner(4, 3) = P.bottomLeftCorner(4, 3) * G.transpose();
  expected.topRightCorner(3, 4) = expected.bottomLeftCorner(4, 3).transpose();
  EXPECT_TRUE(matrices_near(full_cov(s), expected, 1e-14));
  EXPECT_NEAR(s.pose()(2), -kPi + 0.5, 1e-15);
  EXPECT_EQ(Eigen::VectorXd(s.mean().tail(4)), Eigen::VectorXd(x.tail(4)));
}

// ---------------------------------------------------------------------------------------
// Linear predictions with a closed form: v = 0 leaves x and y alone, theta moves by omega dt.

EstimatorSetup setup_with(Problem problem, const Pose2& pose, const Eigen::Matrix3d& cov,
                          const NoiseModel& noise, std::vector<Landmark> map = {}) {
  EstimatorSetup s;
  s.problem = problem;
  s.initial_pose = pose;
  s.initial_cov = cov;
  s.noise = noise;
  s.known_map = std::move(map);
  return s;
}

TEST(LinearPredict, EkfWithZeroSpeedIsTheClosedForm) {
  RandomStream rng(5, 5);
  const Pose2 pose(0.4, -0.3, 1.1);
  const Eigen::Matrix3d P = random_spd(3, 0.01, &rng);
  NoiseModel noise;
  noise.control_cov = diag2(0.02 * 0.02, 0.05 * 0.05);
  noise.process_cov = diag3(1e-6, 2e-6, 3e-6);
  const double dt = 0.2, omega = 0.3;
  ExtendedKalmanFilter ekf(setup_with(Problem::kLocalization, pose, P, noise));
  ASSERT_TRUE(ekf.predict(Control{0.0, omega}, dt));
  // G = I (no distance travelled); V = [dt c, 0; dt s, 0; 0, dt] at the end heading.
  const double end = pose(2) + omega * dt;
  Eigen::Matrix<double, 3, 2> V;
  V << dt * std::cos(end), 0.0, dt * std::sin(end), 0.0, 0.0, dt;
  const Eigen::Matrix3d expected = P + V * noise.control_cov * V.transpose() + noise.process_cov;
  EXPECT_TRUE(matrices_near(ekf.pose_mean(), Pose2(0.4, -0.3, end), 1e-15));
  EXPECT_TRUE(matrices_near(ekf.pose_covariance(), expected, 1e-15));
}

TEST(LinearPredict, EkfAndUkfWithZeroSpeedAndNoSpeedNoiseAreExact) {
  // With v = 0 and no noise on v the motion is linear (theta' = theta + (omega + e) dt), so
  // the UKF must be exact as well: P' = P + diag(0, 0, s_omega^2 dt^2) + R.
  RandomStream rng(6, 6);
  const Eigen::Matrix3d P = random_spd(3, 0.01, &rng);
  NoiseModel noise;
  noise.control_cov = diag2(0.0, 0.05 * 0.05);
  noise.process_cov = diag3(1e-6, 2e-6, 3e-6);
  const double dt = 0.1, omega = -0.7;
  for (const Pose2& pose : {Pose2(0.4, -0.3, 1.1), Pose2(2.0, 1.0, kPi - 0.01)}) {
    const Eigen::Matrix3d expected = P + diag3(0.0, 0.0, 0.05 * 0.05 * dt * dt) + noise.process_cov;
    const Pose2 expected_mean(pose(0), pose(1), wrap_angle(pose(2) + omega * dt));
    for (const std::string name : {"ekf", "ukf"}) {
      SCOPED_TRACE(name + " at theta " + std::to_string(pose(2)));
      auto f = make_estimator(name, setup_with(Problem::kLocalization, pose, P, noise));
      ASSERT_TRUE(f->predict(Control{0.0, omega}, dt));
      EXPECT_TRUE(matrices_near(f->pose_mean(), expected_mean, 1e-14));
      EXPECT_TRUE(matrices_near(f->pose_covariance(), expected, 1e-14));
    }
  }
}

TEST(LinearPredict, UkfHeadingMeanStaysAtPiWhenSigmaPointsStraddleIt) {
  // Heading pi - 1e-3, 0.05 rad sigma: the sigma points lie on both sides of +-pi. The UKF's
  // circular mean keeps the predicted heading at pi - 1e-3 + omega dt; an arithmetic mean
  // of the wrapped points would put it about a radian off.
  NoiseModel noise;
  noise.control_cov = diag2(0.0, 1e-4);
  const Pose2 pose(0.0, 0.0, kPi - 1e-3);
  const Eigen::Matrix3d P = diag3(1e-4, 1e-4, 0.05 * 0.05);
  UnscentedKalmanFilter ukf(setup_with(Problem::kLocalization, pose, P, noise));
  ASSERT_TRUE(ukf.predict(Control{0.0, 0.02}, 0.1));
  EXPECT_NEAR(angle_diff(ukf.pose_mean()(2), kPi + 1e-3), 0.0, 1e-12);
  EXPECT_NEAR(ukf.pose_covariance()(2, 2), 0.05 * 0.05 + 1e-4 * 0.01, 1e-14);
}

// ---------------------------------------------------------------------------------------
// The sparse EKF against the dense textbook EKF on the full state.

struct Drive {
  std::vector<Landmark> landmarks;
  std::vector<Control> commands;  // commands[k]: from step k to k + 1
  std::vector<Scan> scans;        // scans[k]: at step k
  std::vector<Pose2> truth;
};

// A robot circling through a field of landmarks with noisy motion and sightings.
Drive make_drive(int steps, double range_m, std::uint64_t seed, const Pose2& start,
                 const std::vector<Landmark>& landmarks, double v = 0.3, double omega = 0.25,
                 double dt = 0.1) {
  Drive d;
  d.landmarks = landmarks;
  RandomStream noise(seed, 9);
  Pose2 pose = start;
  for (int k = 0; k < steps; ++k) {
    d.truth.push_back(pose);
    Scan scan;
    for (const Landmark& l : landmarks) {
      const Eigen::Vector2d m(l.x_m, l.y_m);
      if ((m - pose.head<2>()).norm() > range_m) continue;
      scan.push_back(
          sighting(l.id, pose, m, Eigen::Vector2d(0.01 * noise.normal(), 0.01 * noise.normal())));
    }
    d.scans.push_back(scan);
    const Control u{v, omega};
    d.commands.push_back(u);
    pose = motion_step(pose, Control{v + 0.01 * noise.normal(), omega + 0.01 * noise.normal()}, dt);
  }
  return d;
}

std::vector<Landmark> scattered_landmarks(int count, std::uint64_t seed) {
  RandomStream rng(seed, 8);
  std::vector<Landmark> l;
  for (int i = 0; i < count; ++i) {
    l.push_back(Landmark{i + 1, 4.0 * rng.uniform() - 2.0, 4.0 * rng.uniform() - 1.0, 0});
  }
  return l;
}

NoiseModel lab_noise() {
  NoiseModel n;
  n.control_cov = diag2(0.01 * 0.01, 0.01 * 0.01);
  n.process_cov = diag3(1e-6, 1e-6, 4e-6);
  n.sensor_cov = diag2(0.01 * 0.01, 0.01 * 0.01);
  return n;
}

void expect_ekf_matches_dense(Problem problem) {
  const std::vector<Landmark> landmarks = scattered_landmarks(8, 31);
  const Drive d = make_drive(80, 1.8, 32, Pose2(0.0, 0.0, 0.2), landmarks);
  const EstimatorSetup setup =
      setup_with(problem, Pose2(0.0, 0.0, 0.2), diag3(1e-4, 2e-4, 1e-4), lab_noise(), landmarks);
  ExtendedKalmanFilter ekf(setup);
  ReferenceDenseEkf dense(setup);
  int max_mapped = 0, max_joint = 0;
  for (std::size_t k = 0; k < d.scans.size(); ++k) {
    SCOPED_TRACE("step " + std::to_string(k));
    if (k > 0) {
      ASSERT_TRUE(ekf.predict(d.commands[k - 1], 0.1));
      dense.predict(d.commands[k - 1], 0.1);
    }
    ASSERT_TRUE(ekf.update(d.scans[k]));
    dense.update(d.scans[k]);
    ASSERT_TRUE(matrices_near(ekf.pose_mean(), dense.pose(), 1e-12));
    ASSERT_TRUE(matrices_near(ekf.pose_covariance(), dense.pose_cov(), 1e-14));
    const std::vector<LandmarkEstimate> map = ekf.landmarks();
    ASSERT_EQ(static_cast<int>(map.size()),
              problem == Problem::kSlam ? (static_cast<int>(dense.mean().size()) - 3) / 2 : 0);
    for (const LandmarkEstimate& e : map) {
      const int i = dense.index_of(e.id);
      ASSERT_GE(i, 0);
      ASSERT_TRUE(matrices_near(e.mean_m, dense.mean().segment<2>(i), 1e-12));
      ASSERT_TRUE(matrices_near(e.cov_m2, dense.cov().block<2, 2>(i, i), 1e-14));
    }
    max_mapped = std::max(max_mapped, static_cast<int>(map.size()));
    max_joint = std::max(max_joint, static_cast<int>(d.scans[k].size()));
  }
  // The comparison must have covered several mapped landmarks and multi-sighting scans.
  if (problem == Problem::kSlam) {
    EXPECT_GE(max_mapped, 5);
  }
  EXPECT_GE(max_joint, 2);
}

TEST(EkfVersusDense, SlamSparseUpdateEqualsDenseTextbookEkf) {
  expect_ekf_matches_dense(Problem::kSlam);
}

TEST(EkfVersusDense, LocalizationEqualsDenseTextbookEkf) {
  expect_ekf_matches_dense(Problem::kLocalization);
}

// ---------------------------------------------------------------------------------------
// Landmark initialization: P_mm = J_m_pose P_rr J_m_pose^T + J_m_z Q J_m_z^T, P_mx = J_m_pose P_rx.

struct InitCase {
  Pose2 pose{0.3, -0.2, 0.4};
  Eigen::Matrix3d P_rr;
  NoiseModel noise = lab_noise();
  Eigen::Vector2d z1{0.45, 0.6};
  Eigen::Vector2d z2{0.452, 0.595};  // a second sighting from the same pose
};

InitCase init_case() {
  InitCase c;
  RandomStream rng(40, 4);
  c.P_rr = random_spd(3, 1e-4, &rng);
  return c;
}

TEST(LandmarkInit, EkfCovarianceIsTheFullLinearizedFormula) {
  const InitCase c = init_case();
  ExtendedKalmanFilter ekf(setup_with(Problem::kSlam, c.pose, c.P_rr, c.noise));
  ASSERT_TRUE(ekf.update({Sighting{7, c.z1(0), c.z1(1), 0}}));
  Eigen::Matrix<double, 2, 3> J_m_pose;
  Eigen::Matrix2d J_m_z;
  const Eigen::Vector2d m = landmark_from_sighting(c.pose, c.z1, &J_m_pose, &J_m_z);
  const Eigen::Matrix2d expected =
      J_m_pose * c.P_rr * J_m_pose.transpose() + J_m_z * c.noise.sensor_cov * J_m_z.transpose();
  const std::vector<LandmarkEstimate> map = ekf.landmarks();
  ASSERT_EQ(map.size(), 1u);
  EXPECT_EQ(map[0].id, 7);
  EXPECT_EQ(map[0].observations, 1);
  EXPECT_TRUE(matrices_near(map[0].mean_m, m, 1e-15));
  EXPECT_TRUE(matrices_near(map[0].cov_m2, expected, 1e-18));
  // The robot is untouched by a first sighting.
  EXPECT_TRUE(matrices_near(ekf.pose_covariance(), c.P_rr, 0.0));
}

TEST(LandmarkInit, EkfCrossCovarianceIsJpTimesRobotCovariance) {
  // Seen again from the same pose, the landmark says nothing about the robot: with
  // h(x, g(x, z)) = z, H_p + H_m J_m_pose = 0, so Cov(x, z2) = P_rr H_p^T + P_xm H_m^T vanishes
  // exactly when P_mx = J_m_pose P_rr. The pose must then be left as it was, and the landmark
  // becomes the average of two sightings: P_mm' = J_m_pose P_rr J_m_pose^T + J_m_z Q J_m_z^T / 2.
  const InitCase c = init_case();
  ExtendedKalmanFilter ekf(setup_with(Problem::kSlam, c.pose, c.P_rr, c.noise));
  ASSERT_TRUE(ekf.update({Sighting{7, c.z1(0), c.z1(1), 0}}));
  ASSERT_TRUE(ekf.update({Sighting{7, c.z2(0), c.z2(1), 0}}));
  Eigen::Matrix<double, 2, 3> J_m_pose;
  Eigen::Matrix2d J_m_z;
  const Eigen::Vector2d m = landmark_from_sighting(c.pose, c.z1, &J_m_pose, &J_m_z);
  EXPECT_TRUE(matrices_near(ekf.pose_mean(), c.pose, 1e-15));
  EXPECT_TRUE(matrices_near(ekf.pose_covariance(), c.P_rr, 1e-18));
  const LandmarkEstimate e = ekf.landmarks().at(0);
  EXPECT_EQ(e.observations, 2);
  // Fixed sizes: GCC 12 warns (-Warray-bounds, a false positive) on a Vector2d expression
  // vectorized into a dynamic vector.
  const Eigen::Vector2d nu = c.z2 - c.z1;
  const Eigen::Vector2d mean_expected = m + 0.5 * J_m_z * nu;
  const Eigen::Matrix2d cov_expected = J_m_pose * c.P_rr * J_m_pose.transpose() +
                                       0.5 * J_m_z * c.noise.sensor_cov * J_m_z.transpose();
  EXPECT_TRUE(matrices_near(e.mean_m, mean_expected, 1e-15));
  EXPECT_TRUE(matrices_near(e.cov_m2, cov_expected, 1e-18));

  // The same re-sighting on a state whose landmark lacks the cross covariance moves the
  // robot: proof that the check above can fail.
  GaussianState wrong(c.pose, c.P_rr);
  wrong.add_landmark(
      7, m,
      J_m_pose * c.P_rr * J_m_pose.transpose() + J_m_z * c.noise.sensor_cov * J_m_z.transpose(),
      Eigen::Matrix<double, 2, 3>::Zero(), Eigen::Matrix<double, 2, 3>::Zero());
  Eigen::Matrix<double, 2, 3> J_z_pose;
  Eigen::Matrix2d J_z_landmark;
  observe_landmark(c.pose, m, &J_z_pose, &J_z_landmark);
  Eigen::MatrixXd H(2, 5);
  H << J_z_pose, J_z_landmark;
  const Eigen::MatrixXd P = full_cov(wrong);
  ASSERT_TRUE(wrong.update(all_states(5), H, H * P * H.transpose() + c.noise.sensor_cov, nu));
  EXPECT_GT((wrong.pose_cov() - c.P_rr).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(LandmarkInit, EkfCrossCovarianceWithEarlierLandmarks) {
  // Robot-landmark and landmark-landmark cross covariances of a landmark started after the
  // robot moved: the dense reference writes them out, and the sparse EKF must then update
  // the whole map the same way when both landmarks are seen together.
  const InitCase c = init_case();
  const EstimatorSetup setup = setup_with(Problem::kSlam, c.pose, c.P_rr, c.noise);
  ExtendedKalmanFilter ekf(setup);
  ReferenceDenseEkf dense(setup);
  const Scan first{Sighting{1, 0.5, 0.3, 0}};
  const Scan second{Sighting{2, 0.4, -0.8, 0}};
  const Scan both{Sighting{1, 0.43, 0.22, 0}, Sighting{2, 0.45, -0.93, 0}};
  for (const Scan* scan : {&first, &second, &both}) {
    if (scan != &first) {
      ASSERT_TRUE(ekf.predict(Control{0.1, 0.3}, 0.5));
      dense.predict(Control{0.1, 0.3}, 0.5);
    }
    ASSERT_TRUE(ekf.update(*scan));
    dense.update(*scan);
  }
  // After landmark 2 is started, P(lm2, lm1) = J_m_pose P(r, lm1); after the joint update every
  // block reflects it.
  EXPECT_TRUE(matrices_near(ekf.pose_covariance(), dense.pose_cov(), 1e-16));
  const std::vector<LandmarkEstimate> map = ekf.landmarks();
  ASSERT_EQ(map.size(), 2u);
  for (const LandmarkEstimate& e : map) {
    const int i = dense.index_of(e.id);
    EXPECT_TRUE(matrices_near(e.cov_m2, dense.cov().block<2, 2>(i, i), 1e-16));
    EXPECT_TRUE(matrices_near(e.mean_m, dense.mean().segment<2>(i), 1e-14));
  }
}

TEST(LandmarkInit, UkfIsCloseToTheEkfForSmallNoise) {
  // The UT keeps second-order terms the EKF drops; with 0.01 m and 0.01 rad noise they are of
  // relative order sigma_theta^2 + sigma_phi^2 ~ 1e-4.
  const InitCase c = init_case();
  ExtendedKalmanFilter ekf(setup_with(Problem::kSlam, c.pose, c.P_rr, c.noise));
  UnscentedKalmanFilter ukf(setup_with(Problem::kSlam, c.pose, c.P_rr, c.noise));
  ASSERT_TRUE(ekf.update({Sighting{7, c.z1(0), c.z1(1), 0}}));
  ASSERT_TRUE(ukf.update({Sighting{7, c.z1(0), c.z1(1), 0}}));
  const LandmarkEstimate e = ekf.landmarks().at(0);
  const LandmarkEstimate u = ukf.landmarks().at(0);
  EXPECT_LT((u.cov_m2 - e.cov_m2).norm(), 2e-3 * e.cov_m2.norm());
  EXPECT_LT((u.mean_m - e.mean_m).norm(), 1e-2 * std::sqrt(e.cov_m2.trace()));
  // Its cross covariance: the re-sighting from the same pose barely moves the robot.
  ASSERT_TRUE(ukf.update({Sighting{7, c.z2(0), c.z2(1), 0}}));
  EXPECT_LT((ukf.pose_covariance() - c.P_rr).norm(), 2e-3 * c.P_rr.norm());
  EXPECT_LT((ukf.pose_mean() - c.pose).norm(), 1e-2 * std::sqrt(c.P_rr.trace()));
}

// ---------------------------------------------------------------------------------------
// Nearly linear: landmarks 1 km away, where the range-bearing model is almost linear in the
// position (curvature ~ sigma / r = 1e-4) and exactly linear in the heading.

TEST(NearlyLinear, EkfAndUkfAgreeOnFarLandmarks) {
  std::vector<Landmark> far;
  for (int i = 0; i < 3; ++i) {
    const double a = 0.3 + i * kTwoPi / 3;
    far.push_back(Landmark{i + 1, 1000.0 * std::cos(a), 1000.0 * std::sin(a), 0});
  }
  NoiseModel noise;
  noise.sensor_cov = diag2(0.1 * 0.1, 1e-4 * 1e-4);
  RandomStream rng(50, 5);
  const Eigen::Matrix3d P = random_spd(3, 0.01, &rng);
  const Pose2 pose(0.5, -0.2, 0.1);
  const Pose2 truth(0.55, -0.25, 0.11);
  Scan scan;
  for (const Landmark& l : far)
    scan.push_back(sighting(l.id, truth, Eigen::Vector2d(l.x_m, l.y_m)));
  ExtendedKalmanFilter ekf(setup_with(Problem::kLocalization, pose, P, noise, far));
  UnscentedKalmanFilter ukf(setup_with(Problem::kLocalization, pose, P, noise, far));
  ASSERT_TRUE(ekf.update(scan));
  ASSERT_TRUE(ukf.update(scan));
  // The update did something substantial...
  EXPECT_GT((ekf.pose_mean() - pose).norm(), 0.03);
  EXPECT_LT(ekf.pose_covariance().trace(), 0.5 * P.trace());
  // ...and both filters agree far inside the posterior uncertainty: each mean component
  // to a small fraction of its sigma, each covariance entry relative to sigma_i sigma_j.
  const Eigen::Matrix3d Pe = ekf.pose_covariance();
  const Eigen::Vector3d sigma = Pe.diagonal().cwiseSqrt();
  const Eigen::Vector3d mean_gap = (ukf.pose_mean() - ekf.pose_mean()).cwiseQuotient(sigma);
  const Eigen::Matrix3d cov_gap =
      (ukf.pose_covariance() - Pe).cwiseQuotient(sigma * sigma.transpose());
  // Measured: 5e-6 and 1.3e-9 (the mean gap is the range curvature sigma^2 / r).
  EXPECT_LT(mean_gap.cwiseAbs().maxCoeff(), 1e-4) << mean_gap.transpose();
  EXPECT_LT(cov_gap.cwiseAbs().maxCoeff(), 1e-7) << cov_gap;
}

// ---------------------------------------------------------------------------------------
// Driving across theta = pi, with landmarks straight behind the robot there.

void expect_tracks_across_pi(const std::string& name, Problem problem) {
  // Circle of radius 1 about the origin, counter-clockwise from (0, -1): theta passes pi
  // at (0, 1), where landmark 2 at (2, 1) is straight behind (bearing +-pi).
  const std::vector<Landmark> landmarks{
      {1, 0.0, 0.0, 0}, {2, 2.0, 1.0, 0}, {3, 2.5, 0.98, 0}, {4, -2.0, 1.5, 0}, {5, 0.0, -2.5, 0}};
  const double v = 0.5, omega = 0.5, dt = 0.1;
  const Pose2 start(0.0, -1.0, 0.0);
  const Drive d = make_drive(260, 10.0, 60, start, landmarks, v, omega, dt);
  const EstimatorSetup setup =
      setup_with(problem, start, diag3(1e-4, 1e-4, 1e-4), lab_noise(), landmarks);
  std::unique_ptr<Estimator> f = make_estimator(name, setup);
  bool bearing_below_pi = false, bearing_above_minus_pi = false;
  int heading_crossings = 0;
  Pose2 previous = start;
  for (std::size_t k = 0; k < d.scans.size(); ++k) {
    SCOPED_TRACE(name + " step " + std::to_string(k));
    if (k > 0) {
      ASSERT_TRUE(f->predict(d.commands[k - 1], dt));
    }
    ASSERT_TRUE(f->update(d.scans[k]));
    for (const Sighting& o : d.scans[k]) {
      bearing_below_pi = bearing_below_pi || o.bearing_rad > kPi - 0.05;
      bearing_above_minus_pi = bearing_above_minus_pi || o.bearing_rad < -kPi + 0.05;
    }
    const Pose2 est = f->pose_mean();
    const Pose2& truth = d.truth[k];
    ASSERT_GT(est(2), -kPi);
    ASSERT_LE(est(2), kPi);
    ASSERT_LT((est.head<2>() - truth.head<2>()).norm(), 0.05);
    ASSERT_LT(std::abs(angle_diff(est(2), truth(2))), 0.03);
    // No 2 pi jump: the estimate turns by about omega dt per step.
    ASSERT_LT(std::abs(angle_diff(est(2), previous(2))), omega * dt + 0.03);
    if (std::abs(est(2) - previous(2)) > kPi) ++heading_crossings;
    previous = est;
  }
  // The drive must really have exercised the +-pi edges.
  EXPECT_TRUE(bearing_below_pi && bearing_above_minus_pi);
  EXPECT_GE(heading_crossings, 2);
}

TEST(AcrossPi, EkfLocalizationTracksTheTruth) {
  expect_tracks_across_pi("ekf", Problem::kLocalization);
}
TEST(AcrossPi, UkfLocalizationTracksTheTruth) {
  expect_tracks_across_pi("ukf", Problem::kLocalization);
}
TEST(AcrossPi, EkfSlamTracksTheTruth) { expect_tracks_across_pi("ekf", Problem::kSlam); }
TEST(AcrossPi, UkfSlamTracksTheTruth) { expect_tracks_across_pi("ukf", Problem::kSlam); }

// ---------------------------------------------------------------------------------------
// Divergence: a failure is a Status, never NaN, and run_filters records it.

TEST(Divergence, UpdateWithNegativeSensorNoiseFailsAndKeepsTheState) {
  NoiseModel noise = lab_noise();
  noise.sensor_cov = diag2(-0.1, -0.1);  // makes S = H P H^T + Q negative definite
  const std::vector<Landmark> map{{1, 1.0, 0.2, 0}};
  const Pose2 pose(0.0, 0.0, 0.0);
  for (const std::string name : {"ekf", "ukf"}) {
    SCOPED_TRACE(name);
    auto f = make_estimator(
        name, setup_with(Problem::kLocalization, pose, diag3(1e-4, 1e-4, 1e-4), noise, map));
    const Status st = f->update({sighting(1, pose, Eigen::Vector2d(1.0, 0.2))});
    EXPECT_FALSE(st);
    EXPECT_FALSE(st.reason().empty());
    EXPECT_TRUE(f->pose_mean().allFinite());
    EXPECT_EQ(f->pose_mean(), pose);
    EXPECT_TRUE(f->pose_covariance().allFinite());
  }
}

SimulationOptions small_world() {
  SimulationOptions sim;
  sim.dt_s = 0.1;
  sim.duration_s = 20.0;
  sim.seed = 3;
  sim.landmarks = {{1, 1.0, 0.2, 0}, {2, 2.0, -0.3, 0}};
  sim.robot.initial_cov = diag3(1e-4, 1e-4, 1e-4);
  sim.robot.speed_mps = 0.2;
  sim.robot.max_turn_rate_radps = 1.0;
  sim.robot.control_noise_cov = diag2(1e-4, 1e-4);
  sim.robot.process_noise_cov = diag3(1e-6, 1e-6, 1e-6);
  sim.sensor.max_range_m = 5.0;
  sim.sensor.noise_cov = diag2(1e-4, 1e-4);
  sim.path.waypoints_m = {Eigen::Vector2d(2.5, 0.0)};
  sim.path.tolerance_m = 0.1;
  return sim;
}

TEST(Divergence, RunFiltersMarksTheFailingFilterAndFinishesTheOthers) {
  SimulationOptions sim = small_world();
  const SimulatedRun run = simulate(sim);
  ASSERT_FALSE(run.steps[0].scan.empty());   // the first update already fails
  sim.sensor.noise_cov = diag2(-0.1, -0.1);  // what the filters are told, not the world
  FilterRunOptions options;
  options.problem = Problem::kLocalization;
  options.filters = {"ekf", "dr", "ukf"};
  const RunRecord record = run_filters(sim, run, options);
  ASSERT_EQ(record.filters.size(), 3u);
  for (int f : {0, 2}) {
    const FilterTrack& t = record.filters[static_cast<std::size_t>(f)];
    SCOPED_TRACE(t.name);
    EXPECT_EQ(t.status, TrackStatus::kDiverged);
    EXPECT_NE(t.reason.find("positive definite"), std::string::npos) << t.reason;
    EXPECT_EQ(t.diverged_step, 0);
    EXPECT_TRUE(t.mean.empty());
    const FilterMetrics m = compute_metrics(record, t);
    EXPECT_EQ(m.status, TrackStatus::kDiverged);
    EXPECT_EQ(m.diverged_step, 0);
  }
  const FilterTrack& dr = record.filters[1];
  EXPECT_EQ(dr.status, TrackStatus::kOk);
  EXPECT_EQ(dr.diverged_step, -1);
  EXPECT_EQ(dr.mean.size(), run.steps.size());
  for (const Pose2& p : dr.mean) EXPECT_TRUE(p.allFinite());
}

TEST(Divergence, AFailureLaterInTheRunKeepsTheGoodSteps) {
  // No landmark in view at the start: the filters run until the first sighting.
  SimulationOptions sim = small_world();
  sim.landmarks = {{1, 2.4, 0.0, 0}};
  sim.sensor.max_range_m = 1.0;
  const SimulatedRun run = simulate(sim);
  int first_scan = -1;
  for (std::size_t k = 0; k < run.steps.size() && first_scan < 0; ++k) {
    if (!run.steps[k].scan.empty()) first_scan = static_cast<int>(k);
  }
  ASSERT_GT(first_scan, 0);
  sim.sensor.noise_cov = diag2(-0.1, -0.1);
  FilterRunOptions options;
  options.problem = Problem::kLocalization;
  options.filters = {"ekf", "ukf"};
  const RunRecord record = run_filters(sim, run, options);
  for (const FilterTrack& t : record.filters) {
    SCOPED_TRACE(t.name);
    EXPECT_EQ(t.status, TrackStatus::kDiverged);
    EXPECT_EQ(t.diverged_step, first_scan);
    EXPECT_EQ(static_cast<int>(t.mean.size()), first_scan);
    for (const Pose2& p : t.mean) EXPECT_TRUE(p.allFinite());
  }
}

// ---------------------------------------------------------------------------------------
// Singular but valid covariances: the scenario contract allows zero standard deviations.

// A regression test: the positivity check after an update once refused zero variances, so
// every localization run with the default Sigma_0 "diverged" at step 0.
TEST(ZeroCovariance, LocalizationUpdateWithAnExactlyKnownStartSucceeds) {
  // pose_std defaults to [0, 0, 0]. A sighting at step 0 then carries no information the
  // filter lacks (C = 0): the update must leave the state as it is, not report a failure.
  NoiseModel noise = lab_noise();
  const std::vector<Landmark> map{{1, 1.0, 0.2, 0}};
  const Pose2 pose(0.0, 0.0, 0.0);
  for (const std::string name : {"ekf", "ukf"}) {
    SCOPED_TRACE(name);
    auto f = make_estimator(
        name, setup_with(Problem::kLocalization, pose, Eigen::Matrix3d::Zero(), noise, map));
    const Status st =
        f->update({sighting(1, pose, Eigen::Vector2d(1.0, 0.2), Eigen::Vector2d(0.01, 0.01))});
    EXPECT_TRUE(st) << st.reason();
    EXPECT_EQ(f->pose_mean(), pose);
    EXPECT_EQ(f->pose_covariance(), Eigen::Matrix3d::Zero());
  }
}

// Regression: psd_sqrt once fell back on Eigen's LDLT, whose info() reports NumericalIssue for
// such matrices, and the UKF refused this valid covariance ("factorization failed").
TEST(ZeroCovariance, UkfPredictWithRankDeficientNoise) {
  // Noise on the speed only, no process noise, exactly known start (all valid scenario
  // values): the augmented covariance is PSD of rank 2 of 5.
  NoiseModel noise;
  noise.control_cov = diag2(1e-4, 0.0);
  noise.sensor_cov = diag2(1e-4, 1e-4);
  for (const std::string name : {"ekf", "ukf"}) {
    SCOPED_TRACE(name);
    auto f = make_estimator(
        name, setup_with(Problem::kLocalization, Pose2(0, 0, 0.3), Eigen::Matrix3d::Zero(), noise));
    for (int k = 0; k < 20; ++k) {
      const Status st = f->predict(Control{0.2, 0.3}, 0.1);
      ASSERT_TRUE(st) << "step " << k << ": " << st.reason();
    }
    EXPECT_TRUE(f->pose_covariance().allFinite());
  }
}

}  // namespace
}  // namespace slamlab
