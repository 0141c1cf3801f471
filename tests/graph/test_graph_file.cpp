// g2o and victoria_park.txt reading, g2o writing, and the round trip.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "graph/graph_file.hpp"

namespace slamlab::graph {
namespace {

// A small simulated graph with range-bearing sightings, poses and landmarks off the truth.
PoseGraph simulated_graph() {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> n(0.0, 1.0);
  PoseGraph g;
  const int poses = 30;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> truth;
  for (int i = 0; i < poses; ++i) {
    truth.push_back(p);
    const double th = p(2) + 0.2;
    p = Eigen::Vector3d(p(0) + std::cos(th), p(1) + std::sin(th), std::remainder(th, 2 * M_PI));
  }
  const std::vector<Eigen::Vector2d> marks = {{0, 3}, {3, 3}, {-2, 5}, {1, 6}};
  for (int i = 0; i < poses; ++i) {
    g.poses.push_back(
        {i, truth[static_cast<std::size_t>(i)] + 0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng))});
  }
  for (std::size_t l = 0; l < marks.size(); ++l) {
    g.landmarks.push_back({100 + static_cast<int>(l), marks[l] + Eigen::Vector2d(0.3, -0.2)});
  }
  const Eigen::Matrix3d odo_info = Eigen::Vector3d(400.0, 400.0, 2500.0).asDiagonal();
  for (int i = 0; i + 1 < poses; ++i) {
    const Eigen::Vector3d& a = truth[static_cast<std::size_t>(i)];
    const Eigen::Vector3d& b = truth[static_cast<std::size_t>(i + 1)];
    const double c = std::cos(a(2)), s = std::sin(a(2));
    const Eigen::Vector2d d = b.head<2>() - a.head<2>();
    Eigen::Vector3d delta(c * d(0) + s * d(1) + 0.05 * n(rng), -s * d(0) + c * d(1) + 0.05 * n(rng),
                          std::remainder(b(2) - a(2) + 0.02 * n(rng), 2 * M_PI));
    g.odometry.push_back({i, i + 1, delta, odo_info});
  }
  for (int i = 0; i < poses; ++i) {
    const Eigen::Vector3d& x = truth[static_cast<std::size_t>(i)];
    for (std::size_t l = 0; l < marks.size(); ++l) {
      const Eigen::Vector2d d = marks[l] - x.head<2>();
      if (d.norm() > 5.0) continue;
      const Eigen::Vector2d z(
          d.norm() + 0.05 * n(rng),
          std::remainder(std::atan2(d(1), d(0)) - x(2) + 0.01 * n(rng), 2 * M_PI));
      g.sightings.push_back({LandmarkEdge::Kind::kRangeBearing, i, 100 + static_cast<int>(l), z,
                             Eigen::Vector2d(400.0, 1e4).asDiagonal()});
    }
  }
  return g;
}

TEST(G2o, RoundTripSolvesToTheSameAnswer) {
  const PoseGraph original = simulated_graph();
  ASSERT_GT(original.sightings.size(), 20u);
  const std::string text = format_g2o(original);
  PoseGraph read;
  std::string why;
  std::istringstream in(text);
  ASSERT_TRUE(parse_g2o(in, "round.g2o", &read, &why)) << why;
  ASSERT_EQ(read.poses.size(), original.poses.size());
  ASSERT_EQ(read.sightings.size(), original.sightings.size());
  // What was written is what is read, bit for bit (17 significant digits).
  PoseGraph expected = to_relative_xy(original);
  for (std::size_t i = 0; i < read.sightings.size(); ++i) {
    EXPECT_EQ(read.sightings[i].z, expected.sightings[i].z);
    EXPECT_EQ(read.sightings[i].information, expected.sightings[i].information);
  }
  // Written again, the same text.
  EXPECT_EQ(format_g2o(read), text);
  // Solved, the same answer as the in-memory graph it stands for.
  GraphCovariances c_read, c_expected;
  const SolveSummary s_read = solve_graph(&read, SolveOptions{}, &c_read);
  const SolveSummary s_expected = solve_graph(&expected, SolveOptions{}, &c_expected);
  ASSERT_TRUE(s_read.converged && s_expected.converged);
  EXPECT_EQ(s_read.final_cost, s_expected.final_cost);
  EXPECT_EQ(s_read.iterations, s_expected.iterations);
  for (std::size_t i = 0; i < read.poses.size(); ++i) {
    EXPECT_EQ(read.poses[i].pose, expected.poses[i].pose) << "pose " << i;
  }
  // And the relative-(x, y) form is the same problem to first order as the range-bearing
  // one: the solutions agree to well within their standard deviations.
  PoseGraph rb = original;
  GraphCovariances c_rb;
  ASSERT_TRUE(solve_graph(&rb, SolveOptions{}, &c_rb).converged);
  for (std::size_t l = 0; l < rb.landmarks.size(); ++l) {
    const double sigma = std::sqrt(c_rb.landmarks[l]->trace());
    EXPECT_LT((rb.landmarks[l].position_m - read.landmarks[l].position_m).norm(), 0.2 * sigma);
  }
}

TEST(G2o, ReadsInformationAsUpperTriangles) {
  std::istringstream in(
      "# a comment\n"
      "VERTEX_SE2 0 0 0 0\n"
      "VERTEX_SE2 1 1.0 0.5 0.1\n"
      "VERTEX_XY 2 3 4\n"
      "\n"
      "EDGE_SE2 0 1 1 0.5 0.1 10 1 2 20 3 30\n"
      "EDGE_SE2_XY 1 2 2 3.5 5 0.5 6\n");
  PoseGraph g;
  std::string why;
  ASSERT_TRUE(parse_g2o(in, "t.g2o", &g, &why)) << why;
  Eigen::Matrix3d I;
  I << 10, 1, 2, 1, 20, 3, 2, 3, 30;
  EXPECT_EQ(g.odometry.at(0).information, I);
  Eigen::Matrix2d J;
  J << 5, 0.5, 0.5, 6;
  EXPECT_EQ(g.sightings.at(0).information, J);
  EXPECT_EQ(g.sightings[0].kind, LandmarkEdge::Kind::kRelativeXY);
  EXPECT_EQ(g.landmarks.at(0).position_m, Eigen::Vector2d(3, 4));
}

struct BadLine {
  const char* text;
  int line;
  const char* says;
};

TEST(G2o, BadLinesNameFileAndLine) {
  const BadLine cases[] = {
      {"VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0\n", 2, "needs 4 fields"},
      {"VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 x 0\n", 2, "'x'"},
      {"VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 5 1 0 0 1 0 0 1 0 1\n", 2, "declared above"},
      {"VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 -1 0 1\n", 3,
       "not positive definite"},
      {"VERTEX_SE2 0 0 0 0\nFIX 0\n", 2, "unknown tag 'FIX'"},
      {"VERTEX_SE2 0 0 0 0\nVERTEX_XY 0 1 1\n", 2, "declared twice"},
      {"VERTEX_SE2 0 0 0 0 7\n", 1, "got 5"},
      {"VERTEX_SE2 -3 0 0 0\n", 1, "non-negative integer"},
  };
  for (const BadLine& c : cases) {
    std::istringstream in(c.text);
    PoseGraph g;
    std::string why;
    EXPECT_FALSE(parse_g2o(in, "bad.g2o", &g, &why)) << c.text;
    EXPECT_NE(why.find("bad.g2o:" + std::to_string(c.line) + ": "), std::string::npos) << why;
    EXPECT_NE(why.find(c.says), std::string::npos) << why;
  }
}

TEST(VictoriaGraph, ReadsCovariancesAndChainsTheOdometry) {
  std::istringstream in(
      "ODOMETRY 0 1 1.0 0 1.5707963267948966 0.0001 0 0 4e-06 0 4e-06\n"
      "ODOMETRY 1 2 2.0 0 0 0.0001 0 0 4e-06 0 4e-06\n"
      "LANDMARK 2 3 1.0 0.0 0.4 0 0.4\n"
      "LANDMARK 1 3 3.0 -1.0 0.4 0.1 0.5\n");
  PoseGraph g;
  std::string why;
  ASSERT_TRUE(parse_victoria_graph(in, "vp.txt", &g, &why)) << why;
  ASSERT_EQ(g.poses.size(), 3u);
  ASSERT_EQ(g.landmarks.size(), 1u);
  EXPECT_NEAR(g.poses[2].pose(0), 1.0, 1e-12);  // turned left by 90 degrees, then 2 m
  EXPECT_NEAR(g.poses[2].pose(1), 2.0, 1e-12);
  // The landmark starts from its first sighting: 1 m ahead of pose 2, which faces +y.
  EXPECT_NEAR(g.landmarks[0].position_m(0), 1.0, 1e-12);
  EXPECT_NEAR(g.landmarks[0].position_m(1), 3.0, 1e-12);
  // The values are a covariance: the information is its inverse.
  EXPECT_NEAR(g.odometry[0].information(0, 0), 1e4, 1e-6);
  EXPECT_NEAR(g.odometry[0].information(2, 2), 2.5e5, 1e-4);
  Eigen::Matrix2d cov;
  cov << 0.4, 0.1, 0.1, 0.5;
  EXPECT_NEAR((g.sightings[1].information * cov - Eigen::Matrix2d::Identity()).norm(), 0.0, 1e-12);
  std::string w;
  EXPECT_TRUE(validate_graph(g, &w)) << w;
}

TEST(VictoriaGraph, BadLinesNameFileAndLine) {
  const BadLine cases[] = {
      {"ODOMETRY 0 1 1 0 0 1 0 0 1 0\n", 1, "needs 11 fields"},
      {"ODOMETRY 0 1 1 0 0 1 0 0 1 0 1\nLANDMARK 7 9 1 1 1 0 1\n", 2, "no earlier ODOMETRY"},
      {"ODOMETRY 0 1 1 0 0 1 0 0 1 0 1\nLANDMARK 1 9 1 1 1 2 1\n", 2, "not positive definite"},
      {"ODOMETRY 0 1 1 0 0 1 0 0 1 0 1\nVERTEX_SE2 0 0 0 0\n", 2, "unknown tag"},
      {"ODOMETRY 0 1 1 0 nan 1 0 0 1 0 1\n", 1, "finite number"},
  };
  for (const BadLine& c : cases) {
    std::istringstream in(c.text);
    PoseGraph g;
    std::string why;
    EXPECT_FALSE(parse_victoria_graph(in, "vp.txt", &g, &why)) << c.text;
    EXPECT_NE(why.find("vp.txt:" + std::to_string(c.line) + ": "), std::string::npos) << why;
    EXPECT_NE(why.find(c.says), std::string::npos) << why;
  }
}

}  // namespace
}  // namespace slamlab::graph
