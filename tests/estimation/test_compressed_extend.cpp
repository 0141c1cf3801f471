// The compressed filter's active set grows instead of folding: a sighting of landmarks
// outside A moves them into A exactly, and the O(n^2 |A|) global update comes only when A
// would outgrow its cap.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "core/gaussian_state.hpp"
#include "core/random.hpp"
#include "sim/slam_workload.hpp"

namespace slamlab {
namespace {

Eigen::MatrixXd random_matrix(int rows, int cols, RandomStream* rng) {
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) m(i, j) = rng->normal();
  return m;
}

Eigen::MatrixXd full_cov(const GaussianState& s) {
  Eigen::MatrixXd P(s.dim(), s.dim());
  for (int i = 0; i < s.dim(); ++i)
    for (int j = 0; j < s.dim(); ++j) P(i, j) = s.cov(i, j);
  return P;
}

double max_abs_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

// Sightings that walk through the map two landmarks at a time, with predictions between:
// each new pair joins A (no fold) until A holds max_active_landmarks, then one fold, then A
// grows again. The state must equal the dense one after every operation.
TEST(CompressedFilterExtension, JoiningLandmarksStayExactAndFoldOnlyAtTheCap) {
  RandomStream rng(31, 4);
  const int landmarks = 24;
  const int n = 3 + 2 * landmarks;
  Eigen::VectorXd x = random_matrix(n, 1, &rng);
  x(2) = 0.3;
  const Eigen::MatrixXd a = random_matrix(n, n, &rng);
  const Eigen::MatrixXd P = a * a.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
  std::vector<int> ids;
  for (int i = 0; i < landmarks; ++i) ids.push_back(i + 1);
  GaussianState dense(x, P, ids), compressed(x, P, ids);
  dense.set_compression({1 << 30, 1.5, 40, 100});
  compressed.set_compression({0, 0.0, 0, 6});  // A = what is sighted, up to 6 landmarks
  std::vector<int> active_dims, fold_counts;
  for (int op = 0; op < 40; ++op) {
    if (op % 2 == 0) {
      const Eigen::Matrix3d G = Eigen::Matrix3d::Identity() + 0.1 * random_matrix(3, 3, &rng);
      const Eigen::MatrixXd b = random_matrix(3, 3, &rng);
      const Eigen::Matrix3d P_rr = G * dense.pose_cov() * G.transpose() + 0.01 * b * b.transpose();
      const Pose2 pose = dense.pose() + 0.05 * random_matrix(3, 1, &rng);
      dense.predict(pose, P_rr, G);
      compressed.predict(pose, P_rr, G);
    } else {
      // Slots k and k + 1 with k = op / 2: one new landmark per sighting after the first.
      const int first = (op / 2) % landmarks;
      std::vector<int> idx{0, 1, 2};
      for (int slot : {first, (first + 1) % landmarks}) {
        idx.push_back(GaussianState::index_of_slot(slot));
        idx.push_back(GaussianState::index_of_slot(slot) + 1);
      }
      const Eigen::MatrixXd H = random_matrix(4, static_cast<int>(idx.size()), &rng);
      const Eigen::MatrixXd S =
          H * dense.block(idx) * H.transpose() + 0.05 * Eigen::MatrixXd::Identity(4, 4);
      const Eigen::VectorXd nu = 0.1 * random_matrix(4, 1, &rng);
      ASSERT_TRUE(dense.update(idx, H, S, nu));
      ASSERT_TRUE(compressed.update(idx, H, S, nu));
      active_dims.push_back(compressed.active_dim());
      fold_counts.push_back(compressed.global_update_count());
    }
    ASSERT_LT(max_abs_diff(dense.mean(), compressed.mean()), 1e-11) << "op " << op;
    ASSERT_LT(max_abs_diff(full_cov(dense), full_cov(compressed)), 1e-11) << "op " << op;
    for (int slot = 0; slot < dense.landmark_count(); ++slot) {
      ASSERT_LT(max_abs_diff(dense.landmark_cov(slot), compressed.landmark_cov(slot)), 1e-11);
      ASSERT_LT(max_abs_diff(dense.landmark_mean(slot), compressed.landmark_mean(slot)), 1e-11);
    }
  }
  // A grows by one landmark a sighting from 2 to the cap of 6 without a fold, then folds
  // once and starts again with the pair sighted: 2, 3, 4, 5, 6, fold, 2, 3, ...
  ASSERT_EQ(active_dims.size(), 20u);
  for (std::size_t k = 0; k < active_dims.size(); ++k) {
    EXPECT_EQ(active_dims[k], 3 + 2 * (2 + static_cast<int>(k % 5))) << "sighting " << k;
    EXPECT_EQ(fold_counts[k], static_cast<int>(k / 5)) << "sighting " << k;
  }
  // Folding what is left gives the dense state too.
  ASSERT_TRUE(compressed.fold_postponed());
  EXPECT_LT(max_abs_diff(full_cov(dense), full_cov(compressed)), 1e-11);
}

// The bench workload: a robot circling among the same landmarks, all mapped, sees about 60
// of them over a whole circle, which fit in A. After the first activation, no sighting
// needs a fold: no step costs O(n^2 |A|).
TEST(CompressedFilterExtension, BenchWorkloadCirclesWithoutAFold) {
  SlamWorkload workload(400, 15);
  auto filter = workload.make_mapped_filter("ekf");
  GaussianState::Compression shipped;  // the defaults, from 400 states: here from the start
  shipped.min_dim = 0;
  filter->set_compression(shipped);
  const int before = filter->state().global_update_count();
  const int steps = 700;  // 2 pi / 0.1 rad/s = 63 s: a little more than one circle
  int first_active_dim = 0, max_active_dim = 0;
  for (int k = 0; k < steps; ++k) {
    const SlamWorkload::Step step = workload.next_step();
    ASSERT_TRUE(filter->predict(step.command, workload.dt_s()));
    ASSERT_TRUE(filter->update(step.scan));
    ASSERT_TRUE(filter->state().compressed()) << "step " << k;
    if (k == 0) first_active_dim = filter->state().active_dim();
    max_active_dim = std::max(max_active_dim, filter->state().active_dim());
  }
  EXPECT_EQ(filter->state().global_update_count(), before);
  // A started as the 15 sighted landmarks, grew as others came into view ...
  EXPECT_EQ(first_active_dim, 3 + 2 * 15);
  EXPECT_GT(max_active_dim, 3 + 2 * 40);
  // ... and stayed within its cap, far below the whole map.
  EXPECT_LE(max_active_dim, 3 + 2 * shipped.max_active_landmarks);
}

}  // namespace
}  // namespace slamlab
