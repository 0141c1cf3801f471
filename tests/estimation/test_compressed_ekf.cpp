// The compressed filter (Guivant and Nebot 2001) is exact: with postponed global updates
// the state must equal the dense filter's after every step, for the EKF and the UKF, while
// landmarks are added, the active set changes, and readers look at the postponed parts.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <memory>

#include "core/angles.hpp"
#include "core/ekf.hpp"
#include "core/gaussian_state.hpp"
#include "core/motion_model.hpp"
#include "core/random.hpp"
#include "core/range_bearing.hpp"
#include "core/ukf.hpp"

namespace slamlab {
namespace {

double max_abs_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

Eigen::MatrixXd full_cov(const GaussianState& s) {
  Eigen::MatrixXd P(s.dim(), s.dim());
  for (int i = 0; i < s.dim(); ++i)
    for (int j = 0; j < s.dim(); ++j) P(i, j) = s.cov(i, j);
  return P;
}

// A robot driving along an aisle of landmarks on a grid 1 m apart (16 x 4), weaving
// gently and seeing every landmark within 2 m: landmarks enter the map as it goes, and the
// active set moves with it.
struct GridWorld {
  std::vector<Landmark> landmarks;
  Pose2 pose = Pose2(-6.0, 0.0, 0.0);
  RandomStream noise{11, 3};

  GridWorld() {
    for (int i = 0; i < 64; ++i) {
      landmarks.push_back(Landmark{i + 1, (i % 16) - 7.5 + 0.13 * (i % 3), (i / 16) - 1.5, 0});
    }
  }
  Control command(int step) const { return Control{0.3, 0.15 * std::sin(step / 30.0)}; }
  Scan scan() {
    Scan out;
    for (const Landmark& l : landmarks) {
      const Eigen::Vector2d z = observe_landmark(pose, Eigen::Vector2d(l.x_m, l.y_m));
      if (z(0) > 2.0) continue;
      out.push_back(Sighting{l.id, z(0) + 0.02 * noise.normal(),
                             wrap_angle(z(1) + 0.01 * noise.normal()), 0});
    }
    return out;
  }
};

EstimatorSetup grid_setup() {
  EstimatorSetup setup;
  setup.problem = Problem::kSlam;
  setup.initial_cov = Eigen::Vector3d(1e-4, 1e-4, 1e-5).asDiagonal();
  setup.noise.control_cov = Eigen::Vector2d(0.02 * 0.02, 0.03 * 0.03).asDiagonal();
  setup.noise.process_cov = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
  setup.noise.sensor_cov = Eigen::Vector2d(0.02 * 0.02, 0.01 * 0.01).asDiagonal();
  return setup;
}

template <class Filter>
void expect_compressed_equals_dense(double tolerance) {
  const EstimatorSetup setup = grid_setup();
  Filter dense(setup), compressed(setup);
  dense.set_compression({1 << 30, 1.5, 40, 100});
  // A small active set, so the run changes it often.
  compressed.set_compression({0, 1.2, 4, 8});
  GridWorld world;
  int steps_compressed = 0;
  double worst = 0.0;
  for (int k = 0; k < 400; ++k) {
    if (k > 0) {
      const Control u = world.command(k);
      world.pose = motion_step(world.pose, u, 0.1);
      ASSERT_TRUE(dense.predict(u, 0.1));
      ASSERT_TRUE(compressed.predict(u, 0.1));
    }
    const Scan scan = world.scan();
    ASSERT_TRUE(dense.update(scan));
    ASSERT_TRUE(compressed.update(scan)) << "step " << k;
    if (compressed.state().compressed()) ++steps_compressed;
    worst = std::max(worst, max_abs_diff(dense.state().mean(), compressed.state().mean()));
    worst = std::max(worst, max_abs_diff(full_cov(dense.state()), full_cov(compressed.state())));
    ASSERT_LT(worst, tolerance) << "step " << k;
  }
  // The run must have exercised both halves: postponed steps and global updates.
  EXPECT_GT(steps_compressed, 300);
  EXPECT_GT(compressed.state().global_update_count(), 3);
  EXPECT_LT(compressed.state().active_dim(), compressed.state().dim());
  EXPECT_EQ(dense.state().global_update_count(), 0);
  // And the readers of the Estimator interface agree too.
  const auto a = dense.landmarks(), b = compressed.landmarks();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GE(a.size(), 20u);  // 26 of the aisle's 64 are passed close enough
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LT(max_abs_diff(a[i].mean_m, b[i].mean_m), tolerance);
    EXPECT_LT(max_abs_diff(a[i].cov_m2, b[i].cov_m2), tolerance);
  }
}

TEST(CompressedFilter, EkfEqualsTheDenseEkfStepByStep) {
  expect_compressed_equals_dense<ExtendedKalmanFilter>(1e-10);
}

TEST(CompressedFilter, UkfEqualsTheDenseUkfStepByStep) {
  expect_compressed_equals_dense<UnscentedKalmanFilter>(1e-10);
}

// The state alone, with arbitrary moments and measurement matrices: predictions, updates
// inside the active set, updates that force a global update, and landmark additions.
TEST(CompressedFilter, StateEqualsDenseStateUnderRandomOperations) {
  RandomStream rng(5, 9);
  auto random_matrix = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = rng.normal();
    return m;
  };
  const int n = 3 + 2 * 30;
  Eigen::VectorXd x = random_matrix(n, 1);
  x(2) = 0.4;
  const Eigen::MatrixXd a = random_matrix(n, n);
  const Eigen::MatrixXd P = a * a.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
  std::vector<int> ids;
  for (int i = 0; i < 30; ++i) ids.push_back(i + 1);
  GaussianState dense(x, P, ids), compressed(x, P, ids);
  dense.set_compression({1 << 30, 1.5, 40, 100});
  compressed.set_compression({0, 0.0, 0, 4});  // A = exactly what is sighted
  int next_id = 100;
  for (int op = 0; op < 60; ++op) {
    const int kind = op % 4;
    if (kind == 0) {
      const Eigen::Matrix3d G = Eigen::Matrix3d::Identity() + 0.1 * random_matrix(3, 3);
      const Eigen::MatrixXd b = random_matrix(3, 3);
      const Eigen::Matrix3d Q = 0.01 * b * b.transpose();
      const Eigen::Matrix3d P_rr = G * dense.pose_cov() * G.transpose() + Q;
      const Pose2 pose = dense.pose() + 0.05 * random_matrix(3, 1);
      dense.predict(pose, P_rr, G);
      compressed.predict(pose, P_rr, G);
    } else if (kind == 3) {
      const Eigen::Matrix<double, 2, 3> J = random_matrix(2, 3);
      const Eigen::Matrix2d Jz = random_matrix(2, 2);
      const Eigen::Matrix2d cov = J * dense.pose_cov() * J.transpose() + 0.01 * Jz * Jz.transpose();
      const Eigen::Vector2d m = random_matrix(2, 1);
      const Eigen::Matrix<double, 2, 3> cross = J * dense.pose_cov();
      ASSERT_TRUE(dense.add_landmark(next_id, m, cov, J, cross));
      ASSERT_TRUE(compressed.add_landmark(next_id, m, cov, J, cross));
      ++next_id;
    } else {
      // Sightings of two landmarks: the same pair for a while (postponed), then others.
      const int landmarks = (dense.dim() - 3) / 2;
      const int first = (op / 8) % landmarks;
      const int second = (first + 1 + op / 16) % landmarks;
      std::vector<int> idx{0, 1, 2};
      for (int slot : {first, second}) {
        idx.push_back(GaussianState::index_of_slot(slot));
        idx.push_back(GaussianState::index_of_slot(slot) + 1);
      }
      const Eigen::MatrixXd H = random_matrix(4, static_cast<int>(idx.size()));
      const Eigen::MatrixXd S =
          H * dense.block(idx) * H.transpose() + 0.05 * Eigen::MatrixXd::Identity(4, 4);
      const Eigen::VectorXd nu = 0.1 * random_matrix(4, 1);
      ASSERT_TRUE(dense.update(idx, H, S, nu));
      ASSERT_TRUE(compressed.update(idx, H, S, nu));
    }
    ASSERT_LT(max_abs_diff(dense.mean(), compressed.mean()), 1e-11) << "op " << op;
    ASSERT_LT(max_abs_diff(full_cov(dense), full_cov(compressed)), 1e-11) << "op " << op;
    for (int slot = 0; slot < dense.landmark_count(); ++slot) {
      ASSERT_LT(max_abs_diff(dense.landmark_cov(slot), compressed.landmark_cov(slot)), 1e-11);
      ASSERT_LT(max_abs_diff(dense.landmark_mean(slot), compressed.landmark_mean(slot)), 1e-11);
    }
  }
  EXPECT_GT(compressed.global_update_count(), 2);
}

// The workload of `slamlab bench` (no fold over a whole circle): test_compressed_extend.cpp.

}  // namespace
}  // namespace slamlab
