// The smoother's factors: analytic Jacobians against numeric ones, and the cost they make.

#include <gtest/gtest.h>

#include <random>

#include "graph/pose_graph.hpp"
#include "support/numeric_jacobian.hpp"

namespace slamlab::graph {
namespace {

using slamlab::testing::jacobians_match;
using slamlab::testing::numeric_jacobian;

Eigen::Matrix3d random_information3(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3d A;
  for (int i = 0; i < 9; ++i) A(i / 3, i % 3) = u(rng);
  return A * A.transpose() + 0.5 * Eigen::Matrix3d::Identity();
}

Eigen::Matrix2d random_information2(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix2d A;
  for (int i = 0; i < 4; ++i) A(i / 2, i % 2) = u(rng);
  return A * A.transpose() + 0.5 * Eigen::Matrix2d::Identity();
}

TEST(GraphFactors, OdometryJacobiansMatchNumeric) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    // The measurement near the truth, so the wrapped angle residual is away from +-pi.
    OdometryEdge edge;
    Eigen::Matrix3d Ja, Jb;
    edge.information = Eigen::Matrix3d::Identity();
    edge.delta = odometry_residual(a, b, edge);  // the prediction from a zero measurement
    edge.delta += Eigen::Vector3d(0.1, -0.2, 0.05);
    edge.information = random_information3(rng);
    odometry_residual(a, b, edge, &Ja, &Jb);
    const auto f_a = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      return odometry_residual(x, b, edge);
    };
    const auto f_b = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      return odometry_residual(a, x, edge);
    };
    EXPECT_TRUE(jacobians_match(Ja, numeric_jacobian(f_a, a))) << "trial " << trial;
    EXPECT_TRUE(jacobians_match(Jb, numeric_jacobian(f_b, b))) << "trial " << trial;
  }
}

TEST(GraphFactors, LandmarkJacobiansMatchNumericForBothKinds) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (const LandmarkEdge::Kind kind :
       {LandmarkEdge::Kind::kRangeBearing, LandmarkEdge::Kind::kRelativeXY}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::Vector3d pose(u(rng), u(rng), 0.6 * u(rng));
      Eigen::Vector2d m(u(rng), u(rng));
      if ((m - pose.head<2>()).norm() < 0.5) m += Eigen::Vector2d(2.0, 2.0);
      LandmarkEdge edge{kind, 0, 1, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity()};
      edge.z = landmark_residual(pose, m, edge) + Eigen::Vector2d(0.05, -0.03);
      edge.information = random_information2(rng);
      Eigen::Matrix<double, 2, 3> Jp;
      Eigen::Matrix2d Jm;
      landmark_residual(pose, m, edge, &Jp, &Jm);
      const auto f_p = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
        return landmark_residual(x, m, edge);
      };
      const auto f_m = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
        return landmark_residual(pose, x, edge);
      };
      EXPECT_TRUE(jacobians_match(Jp, numeric_jacobian(f_p, pose))) << "trial " << trial;
      EXPECT_TRUE(jacobians_match(Jm, numeric_jacobian(f_m, m))) << "trial " << trial;
    }
  }
}

TEST(GraphFactors, AngleResidualIsWrapped) {
  // Headings just either side of pi are 0.02 rad apart, not 2 pi - 0.02.
  OdometryEdge edge{0, 1, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()};
  const Eigen::Vector3d a(0.0, 0.0, 3.13), b(0.0, 0.0, -3.13);
  const Eigen::Vector3d r = odometry_residual(a, b, edge);
  EXPECT_NEAR(r(2), 2.0 * 3.14159265358979323846 - 6.26, 1e-12);
  LandmarkEdge seen{LandmarkEdge::Kind::kRangeBearing, 0, 1, Eigen::Vector2d(1.0, 3.1),
                    Eigen::Matrix2d::Identity()};
  // The landmark straight behind: bearing pi; measured 3.1, residual about 0.04 (not -6.24).
  const Eigen::Vector2d e = landmark_residual(Eigen::Vector3d::Zero(), {-1.0, -1e-9}, seen);
  EXPECT_NEAR(e(1), -3.14159265358979323846 - 3.1 + 2.0 * 3.14159265358979323846, 1e-6);
}

TEST(GraphFactors, CostIsHalfTheWhitenedSquares) {
  PoseGraph g;
  g.poses = {{0, Eigen::Vector3d::Zero()}, {1, Eigen::Vector3d(1.0, 0.0, 0.0)}};
  Eigen::Matrix3d info = Eigen::Vector3d(4.0, 9.0, 16.0).asDiagonal();
  g.odometry.push_back({0, 1, Eigen::Vector3d(0.5, 0.0, 0.0), info});
  // e = (0.5, 0, 0): cost 0.5 * 4 * 0.25.
  EXPECT_DOUBLE_EQ(graph_cost(g), 0.5);
}

TEST(RobustLossText, ParsesAndRefuses) {
  RobustLoss loss = RobustLoss::kNone;
  double scale = 0.0;
  std::string why;
  EXPECT_TRUE(parse_robust_loss("huber:2.5", &loss, &scale, &why));
  EXPECT_EQ(loss, RobustLoss::kHuber);
  EXPECT_EQ(scale, 2.5);
  EXPECT_TRUE(parse_robust_loss("cauchy", &loss, &scale, &why));
  EXPECT_EQ(loss, RobustLoss::kCauchy);
  EXPECT_EQ(scale, 1.0);
  EXPECT_TRUE(parse_robust_loss("none", &loss, &scale, &why));
  EXPECT_EQ(loss, RobustLoss::kNone);
  EXPECT_FALSE(parse_robust_loss("huber:-1", &loss, &scale, &why));
  EXPECT_NE(why.find("positive"), std::string::npos);
  EXPECT_FALSE(parse_robust_loss("tukey:1", &loss, &scale, &why));
  EXPECT_NE(why.find("tukey"), std::string::npos);
  EXPECT_FALSE(parse_robust_loss("huber:1x", &loss, &scale, &why));
}

}  // namespace
}  // namespace slamlab::graph
