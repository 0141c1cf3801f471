// The solver against the closed form of a linear problem, robust losses against an outlier,
// and the marginal covariances.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "graph/pose_graph.hpp"
#include "support/numeric_jacobian.hpp"

namespace slamlab::graph {
namespace {

// With every heading pinned at 0 (exact heading odometry and a very tight heading
// information), the SE(2) factors become linear in the positions: odometry measures
// p_to - p_from, a relative-(x, y) sighting m - p. The MAP estimate is then weighted linear
// least squares, x = (A^T W A)^-1 A^T W b, and its covariance (A^T W A)^-1.
TEST(GraphSolve, LinearChainMatchesTheClosedForm) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  const int poses = 6;
  const int landmarks = 3;
  PoseGraph g;
  for (int i = 0; i < poses; ++i) g.poses.push_back({i, Eigen::Vector3d(1.0 * i, 0.0, 0.0)});
  for (int l = 0; l < landmarks; ++l) {
    g.landmarks.push_back({poses + l, Eigen::Vector2d(2.0 * l + 0.5, 3.0)});
  }
  const double heading_information = 1e12;
  Eigen::Matrix2d odo_xy_info;
  odo_xy_info << 30.0, 5.0, 5.0, 10.0;
  for (int i = 0; i + 1 < poses; ++i) {
    Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
    info.topLeftCorner<2, 2>() = odo_xy_info;
    info(2, 2) = heading_information;
    g.odometry.push_back({i, i + 1, Eigen::Vector3d(1.0 + noise(rng), noise(rng), 0.0), info});
  }
  Eigen::Matrix2d sight_info;
  sight_info << 20.0, -4.0, -4.0, 15.0;
  for (int i = 0; i < poses; ++i) {
    for (int l = 0; l < landmarks; ++l) {
      if ((i + l) % 2) continue;
      const Eigen::Vector2d truth = Eigen::Vector2d(2.0 * l + 0.5, 3.0) - Eigen::Vector2d(i, 0.0);
      g.sightings.push_back({LandmarkEdge::Kind::kRelativeXY, i, poses + l,
                             truth + Eigen::Vector2d(noise(rng), noise(rng)), sight_info});
    }
  }
  Eigen::Matrix3d prior_info = Eigen::Vector3d(100.0, 100.0, heading_information).asDiagonal();
  g.prior = PosePrior{0, Eigen::Vector3d(0.05, -0.02, 0.0), prior_info};
  // The closed form over the positions (x_i, y_i) then (mx_l, my_l).
  const int n = 2 * (poses + landmarks);
  const int rows = 2 * (1 + static_cast<int>(g.odometry.size() + g.sightings.size()));
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, n);
  Eigen::VectorXd b(rows);
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(rows, rows);
  int r = 0;
  A.block<2, 2>(0, 0).setIdentity();
  b.head<2>() = g.prior->mean.head<2>();
  W.block<2, 2>(0, 0) = prior_info.topLeftCorner<2, 2>();
  r = 2;
  for (const OdometryEdge& e : g.odometry) {
    A.block<2, 2>(r, 2 * e.to).setIdentity();
    A.block<2, 2>(r, 2 * e.from) = -Eigen::Matrix2d::Identity();
    b.segment<2>(r) = e.delta.head<2>();
    W.block<2, 2>(r, r) = odo_xy_info;
    r += 2;
  }
  for (const LandmarkEdge& e : g.sightings) {
    A.block<2, 2>(r, 2 * e.landmark).setIdentity();
    A.block<2, 2>(r, 2 * e.pose) = -Eigen::Matrix2d::Identity();
    b.segment<2>(r) = e.z;
    W.block<2, 2>(r, r) = sight_info;
    r += 2;
  }
  const Eigen::MatrixXd information = A.transpose() * W * A;
  const Eigen::VectorXd x = information.ldlt().solve(A.transpose() * W * b);
  const Eigen::MatrixXd cov = information.inverse();

  GraphCovariances c;
  SolveOptions tight;
  tight.function_tolerance = 1e-15;
  tight.parameter_tolerance = 1e-15;
  tight.gradient_tolerance = 1e-15;
  const SolveSummary s = solve_graph(&g, tight, &c);
  ASSERT_TRUE(s.usable) << s.termination;
  ASSERT_TRUE(s.covariance_ok) << s.covariance_message;
  for (int i = 0; i < poses; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    EXPECT_NEAR(g.poses[ui].pose(0), x(2 * i), 1e-7) << "pose " << i;
    EXPECT_NEAR(g.poses[ui].pose(1), x(2 * i + 1), 1e-7) << "pose " << i;
    EXPECT_NEAR(g.poses[ui].pose(2), 0.0, 1e-8);
    ASSERT_TRUE(c.poses[ui].has_value());
    EXPECT_TRUE(slamlab::testing::matrices_near(c.poses[ui]->topLeftCorner<2, 2>(),
                                                cov.block<2, 2>(2 * i, 2 * i), 1e-9));
  }
  for (int l = 0; l < landmarks; ++l) {
    const auto ul = static_cast<std::size_t>(l);
    const int k = poses + l;
    EXPECT_NEAR(g.landmarks[ul].position_m(0), x(2 * k), 1e-7);
    EXPECT_NEAR(g.landmarks[ul].position_m(1), x(2 * k + 1), 1e-7);
    EXPECT_TRUE(
        slamlab::testing::matrices_near(*c.landmarks[ul], cov.block<2, 2>(2 * k, 2 * k), 1e-9));
  }
  // Ceres' cost is half the weighted squares, the same as ours at the solution.
  EXPECT_NEAR(s.final_cost, graph_cost(g), 1e-9 * std::max(1.0, s.final_cost));
  const Eigen::VectorXd res = A * x - b;
  EXPECT_NEAR(s.final_cost, 0.5 * res.dot(W * res), 1e-6);
  EXPECT_LE(s.iterations, 20) << s.termination;
}

// A square loop of range-bearing sightings with one wild sighting: the robust losses keep the
// landmark near the truth where plain least squares is dragged off.
TEST(GraphSolve, RobustLossResistsAnOutlier) {
  auto build = [] {
    PoseGraph g;
    const double step = 2.0;
    Eigen::Vector3d truth[4] = {{0, 0, 0}, {step, 0, 0}, {step, step, 0}, {0, step, 0}};
    for (int i = 0; i < 4; ++i) g.poses.push_back({i, truth[i]});
    g.landmarks.push_back({10, Eigen::Vector2d(1.0, 1.0)});
    const Eigen::Vector2d m(1.0, 3.0);
    const Eigen::Matrix3d odo = Eigen::Vector3d(1e4, 1e4, 1e4).asDiagonal();
    for (int i = 0; i + 1 < 4; ++i) {
      g.odometry.push_back({i, i + 1, truth[i + 1] - truth[i], odo});
    }
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d d = m - truth[i].head<2>();
      Eigen::Vector2d z(d.norm(), std::atan2(d(1), d(0)));
      if (i == 2) z(0) += 5.0;  // the outlier: 50 standard deviations
      g.sightings.push_back(
          {LandmarkEdge::Kind::kRangeBearing, i, 10, z, Eigen::Vector2d(100.0, 1e4).asDiagonal()});
    }
    return g;
  };
  const Eigen::Vector2d truth(1.0, 3.0);
  PoseGraph plain = build(), huber = build(), cauchy = build();
  SolveOptions o;
  ASSERT_TRUE(solve_graph(&plain, o).usable);
  o.loss = RobustLoss::kHuber;
  ASSERT_TRUE(solve_graph(&huber, o).usable);
  o.loss = RobustLoss::kCauchy;
  ASSERT_TRUE(solve_graph(&cauchy, o).usable);
  const double e_plain = (plain.landmarks[0].position_m - truth).norm();
  const double e_huber = (huber.landmarks[0].position_m - truth).norm();
  const double e_cauchy = (cauchy.landmarks[0].position_m - truth).norm();
  EXPECT_GT(e_plain, 0.05);
  EXPECT_LT(e_huber, 0.5 * e_plain);
  EXPECT_LT(e_cauchy, 0.02);
}

TEST(GraphSolve, SameInputSameBits) {
  auto build = [] {
    PoseGraph g;
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0.0, 0.05);
    for (int i = 0; i < 20; ++i)
      g.poses.push_back({i, Eigen::Vector3d(i + n(rng), n(rng), n(rng))});
    for (int i = 0; i + 1 < 20; ++i) {
      g.odometry.push_back({i, i + 1, Eigen::Vector3d(1.0, 0.0, 0.1), Eigen::Matrix3d::Identity()});
    }
    return g;
  };
  PoseGraph a = build(), b = build();
  GraphCovariances ca, cb;
  solve_graph(&a, SolveOptions{}, &ca);
  solve_graph(&b, SolveOptions{}, &cb);
  for (std::size_t i = 0; i < a.poses.size(); ++i) {
    EXPECT_EQ(a.poses[i].pose, b.poses[i].pose);
    EXPECT_EQ(*ca.poses[i], *cb.poses[i]);
  }
  EXPECT_EQ(*ca.poses[0], Eigen::Matrix3d::Zero());  // the gauge, held fixed
}

TEST(GraphValidate, RefusesBrokenGraphs) {
  PoseGraph g;
  std::string why;
  EXPECT_FALSE(validate_graph(g, &why));
  g.poses = {{0, Eigen::Vector3d::Zero()}, {1, Eigen::Vector3d::Zero()}};
  g.odometry.push_back({0, 2, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()});
  EXPECT_FALSE(validate_graph(g, &why));
  EXPECT_NE(why.find("0 -> 2"), std::string::npos) << why;
  g.odometry[0].to = 1;
  g.odometry[0].information(2, 2) = -1.0;
  EXPECT_FALSE(validate_graph(g, &why));
  EXPECT_NE(why.find("positive definite"), std::string::npos) << why;
  g.odometry[0].information(2, 2) = 1.0;
  EXPECT_TRUE(validate_graph(g, &why)) << why;
}

}  // namespace
}  // namespace slamlab::graph
