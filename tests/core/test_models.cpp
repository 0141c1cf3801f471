// The motion and range-bearing models (docs/models.md, Motion and Sensing): values by hand, every
// analytic Jacobian against the central-difference one over a parameterized set of points (manif
// style: identity, near it, random, and headings and bearings on both sides of +-pi), and angle
// wrapping.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/angles.hpp"
#include "core/motion_model.hpp"
#include "core/random.hpp"
#include "core/range_bearing.hpp"
#include "support/numeric_jacobian.hpp"

namespace slamlab {
namespace {

using testing::jacobians_match;
using testing::numeric_jacobian;

const std::vector<bool> kPoseOut{false, false, true};  // motion_step: theta' is an angle
const std::vector<bool> kZOut{false, true};            // observe_landmark: bearing is an angle

// ---------------------------------------------------------------------------------------
// Angles

TEST(Angles, WrapOfPiAndMinusPiIsPi) {
  EXPECT_EQ(wrap_angle(kPi), kPi);
  EXPECT_EQ(wrap_angle(-kPi), kPi);  // (-pi, pi]: -pi itself is excluded
  EXPECT_EQ(wrap_angle(0.0), 0.0);
  EXPECT_EQ(wrap_angle(1.0), 1.0);  // in-range values are untouched
  EXPECT_EQ(wrap_angle(-1.0), -1.0);
  const double just_above_minus_pi = std::nextafter(-kPi, 0.0);
  EXPECT_EQ(wrap_angle(just_above_minus_pi), just_above_minus_pi);
  EXPECT_NEAR(wrap_angle(std::nextafter(-kPi, -10.0)), kPi, 1e-15);
}

TEST(Angles, WrapLandsInHalfOpenRangeAndKeepsTheDirection) {
  std::vector<double> inputs;
  for (int k = -7; k <= 7; ++k) {
    const double multiple = k * kPi;  // the edges of the range, and a few ulps either side
    inputs.push_back(multiple);
    inputs.push_back(std::nextafter(multiple, -1e9));
    inputs.push_back(std::nextafter(multiple, 1e9));
  }
  for (double x = -25.0; x <= 25.0; x += 0.0137) inputs.push_back(x);
  for (double x : inputs) {
    const double w = wrap_angle(x);
    EXPECT_GT(w, -kPi) << "x = " << x;
    EXPECT_LE(w, kPi) << "x = " << x;
    // Same direction: x - w is a whole number of turns.
    const double turns = (x - w) / kTwoPi;
    EXPECT_NEAR(turns, std::round(turns), 1e-12) << "x = " << x;
  }
}

TEST(Angles, DifferenceIsTheShortWayAcrossPi) {
  EXPECT_NEAR(angle_diff(kPi - 0.1, -kPi + 0.1), -0.2, 1e-12);
  EXPECT_NEAR(angle_diff(-kPi + 0.1, kPi - 0.1), 0.2, 1e-12);
  EXPECT_NEAR(angle_diff(0.3, -0.2), 0.5, 1e-15);
  EXPECT_EQ(angle_diff(kPi, -kPi), 0.0);
}

// ---------------------------------------------------------------------------------------
// The numeric helper itself: it must wrap angle outputs, or every bearing test near +-pi
// would compare against a difference of about 2 pi / (2 h).

TEST(NumericJacobian, ExactForALinearMap) {
  Eigen::MatrixXd A(2, 3);
  A << 1, -2, 3, 0.5, 4, -1;
  const Eigen::Vector2d b(0.3, -0.7);
  auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return A * x + b; };
  EXPECT_TRUE(jacobians_match(A, numeric_jacobian(f, Eigen::Vector3d(1, 2, 3)), 1e-9));
}

TEST(NumericJacobian, WrapsAngleOutputsThatCrossPi) {
  // atan2(y, x) at (-1, 0): d/dy = x / (x^2 + y^2) = -1, and the value jumps from +pi to -pi
  // between y + h and y - h.
  auto f = [](const Eigen::VectorXd& p) -> Eigen::VectorXd {
    return Eigen::VectorXd::Constant(1, std::atan2(p(1), p(0)));
  };
  const Eigen::Vector2d at(-1.0, 0.0);
  Eigen::MatrixXd expected(1, 2);
  expected << 0.0, -1.0;
  EXPECT_TRUE(jacobians_match(expected, numeric_jacobian(f, at, {true}), 1e-8));
  EXPECT_GT(std::abs(numeric_jacobian(f, at, {false})(0, 1)), 1e4);  // why the flag exists
}

// ---------------------------------------------------------------------------------------
// Model values by hand

TEST(MotionModel, MovesAlongTheHeadingAtTheEndOfTheStep) {
  const Pose2 pose(1.0, 2.0, 0.3);
  const Pose2 next = motion_step(pose, Control{0.5, 0.2}, 0.1);
  EXPECT_NEAR(next(0), 1.0 + 0.05 * std::cos(0.32), 1e-15);
  EXPECT_NEAR(next(1), 2.0 + 0.05 * std::sin(0.32), 1e-15);
  EXPECT_NEAR(next(2), 0.32, 1e-15);
}

TEST(MotionModel, HeadingIsWrappedAcrossPi) {
  const Pose2 next = motion_step(Pose2(0, 0, kPi - 0.01), Control{1.0, 1.0}, 0.1);
  EXPECT_NEAR(next(2), -kPi + 0.09, 1e-12);
  EXPECT_NEAR(next(0), 0.1 * std::cos(kPi + 0.09), 1e-15);
}

TEST(MotionModel, JacobianOutputsDoNotChangeTheValue) {
  const Pose2 pose(0.4, -1.2, 2.9);
  const Control u{0.7, -0.4};
  Eigen::Matrix3d J_f_pose;
  Eigen::Matrix<double, 3, 2> J_f_u;
  EXPECT_EQ(motion_step(pose, u, 0.1), motion_step(pose, u, 0.1, &J_f_pose, &J_f_u));
  EXPECT_EQ(motion_step(pose, u, 0.1), motion_step(pose, u, 0.1, nullptr, &J_f_u));
}

TEST(RangeBearing, ValuesByHand) {
  const Pose2 pose(1.0, 1.0, kPi / 2);
  Eigen::Vector2d z = observe_landmark(pose, Eigen::Vector2d(1.0, 3.0));
  EXPECT_NEAR(z(0), 2.0, 1e-15);
  EXPECT_NEAR(z(1), 0.0, 1e-15);
  z = observe_landmark(pose, Eigen::Vector2d(0.0, 1.0));  // to the robot's left
  EXPECT_NEAR(z(0), 1.0, 1e-15);
  EXPECT_NEAR(z(1), kPi / 2, 1e-15);
  z = observe_landmark(pose, Eigen::Vector2d(3.0, 1.0));  // to its right
  EXPECT_NEAR(z(1), -kPi / 2, 1e-15);
}

TEST(RangeBearing, BearingStraightBehindIsPlusPi) {
  EXPECT_EQ(observe_landmark(Pose2(0, 0, 0), Eigen::Vector2d(-1, 0))(1), kPi);
  EXPECT_EQ(observe_landmark(Pose2(0, 0, kPi), Eigen::Vector2d(1, 0))(1), kPi);
}

TEST(RangeBearing, InverseSightingRoundTrips) {
  RandomStream rng(11, 0);
  for (int i = 0; i < 200; ++i) {
    const Pose2 pose(4 * rng.uniform() - 2, 4 * rng.uniform() - 2,
                     wrap_angle(kTwoPi * rng.uniform()));
    const Eigen::Vector2d m(4 * rng.uniform() - 2, 4 * rng.uniform() - 2);
    const Eigen::Vector2d z = observe_landmark(pose, m);
    EXPECT_LT((landmark_from_sighting(pose, z) - m).norm(), 1e-12);
    const Eigen::Vector2d z_back = observe_landmark(pose, landmark_from_sighting(pose, z));
    EXPECT_NEAR(z_back(0), z(0), 1e-12);
    EXPECT_NEAR(angle_diff(z_back(1), z(1)), 0.0, 1e-12);
  }
}

// ---------------------------------------------------------------------------------------
// Jacobians against the numeric helper, one fixture over many points.

struct ModelPoint {
  std::string name;
  Pose2 pose;
  Control u;
  double dt_s;
  Eigen::Vector2d landmark_m;  // for observe_landmark
  Eigen::Vector2d z;           // for landmark_from_sighting
};

std::vector<ModelPoint> model_points() {
  std::vector<ModelPoint> p;
  const double tiny = 1e-9;
  p.push_back({"identity", Pose2(0, 0, 0), {0.0, 0.0}, 0.1, {1, 0}, {1, 0}});
  p.push_back({"identity_moving", Pose2(0, 0, 0), {1.0, 0.0}, 0.1, {1, 0}, {1, 0}});
  p.push_back(
      {"near_identity", Pose2(1e-4, -2e-4, 1e-4), {1e-3, -1e-3}, 0.1, {1 + 1e-4, 1e-4}, {1, 1e-4}});
  // Headings on both sides of pi, a step that crosses it, and exactly pi.
  p.push_back(
      {"heading_below_pi", Pose2(0.5, 0.5, kPi - tiny), {0.3, 0.5}, 0.1, {2, 0.7}, {0.8, 0.4}});
  p.push_back({"heading_above_minus_pi",
               Pose2(0.5, 0.5, -kPi + tiny),
               {0.3, -0.5},
               0.1,
               {-2, 0.2},
               {0.8, -0.4}});
  p.push_back({"heading_exactly_pi", Pose2(-1, 2, kPi), {0.2, 0.0}, 0.2, {-3, 2}, {1.2, 0.1}});
  p.push_back({"step_crosses_pi", Pose2(0, 0, kPi - 0.01), {0.5, 0.3}, 0.1, {1, 1}, {1, 1}});
  p.push_back(
      {"step_crosses_minus_pi", Pose2(0, 0, -kPi + 0.01), {0.5, -0.3}, 0.1, {1, -1}, {1, -1}});
  // Bearings on both sides of +-pi: the landmark is straight behind the robot.
  p.push_back({"bearing_below_pi", Pose2(0, 0, 0), {0.1, 0.1}, 0.1, {-2, tiny}, {1.5, kPi - tiny}});
  p.push_back(
      {"bearing_above_minus_pi", Pose2(0, 0, 0), {0.1, 0.1}, 0.1, {-2, -tiny}, {1.5, -kPi + tiny}});
  p.push_back(
      {"bearing_pi_heading_pi", Pose2(1, 1, kPi - tiny), {0.1, -0.1}, 0.1, {3, 1}, {0.4, kPi}});
  p.push_back({"bearing_minus_pi_heading_minus_pi",
               Pose2(1, 1, -kPi + tiny),
               {0.1, 0.1},
               0.1,
               {3, 1 - tiny},
               {0.4, -kPi + tiny}});
  // Random points; RandomStream makes them the same under every standard library.
  RandomStream rng(2024, 0);
  for (int i = 0; i < 24; ++i) {
    const Pose2 pose(10 * rng.uniform() - 5, 10 * rng.uniform() - 5,
                     wrap_angle(kTwoPi * rng.uniform()));
    const Control u{3 * rng.uniform() - 1, 4 * rng.uniform() - 2};
    const double dt = 0.01 + rng.uniform();
    const double range = 0.2 + 10 * rng.uniform();
    const double direction = kTwoPi * rng.uniform();
    const Eigen::Vector2d landmark =
        pose.head<2>() + range * Eigen::Vector2d(std::cos(direction), std::sin(direction));
    const Eigen::Vector2d z(0.1 + 10 * rng.uniform(), wrap_angle(kTwoPi * rng.uniform()));
    p.push_back({"random_" + std::to_string(i), pose, u, dt, landmark, z});
  }
  return p;
}

class ModelJacobians : public ::testing::TestWithParam<ModelPoint> {};

TEST_P(ModelJacobians, MotionStepJ_f_pose) {
  const ModelPoint& p = GetParam();
  Eigen::Matrix3d J_f_pose;
  motion_step(p.pose, p.u, p.dt_s, &J_f_pose, nullptr);
  auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return motion_step(Pose2(x), p.u, p.dt_s);
  };
  EXPECT_TRUE(jacobians_match(J_f_pose, numeric_jacobian(f, p.pose, kPoseOut)));
}

TEST_P(ModelJacobians, MotionStepJ_f_u) {
  const ModelPoint& p = GetParam();
  Eigen::Matrix<double, 3, 2> J_f_u;
  motion_step(p.pose, p.u, p.dt_s, nullptr, &J_f_u);
  auto f = [&](const Eigen::VectorXd& u) -> Eigen::VectorXd {
    return motion_step(p.pose, Control{u(0), u(1)}, p.dt_s);
  };
  EXPECT_TRUE(jacobians_match(
      J_f_u, numeric_jacobian(f, Eigen::Vector2d(p.u.v_mps, p.u.omega_radps), kPoseOut)));
}

TEST_P(ModelJacobians, ObserveLandmarkJ_z_pose) {
  const ModelPoint& p = GetParam();
  Eigen::Matrix<double, 2, 3> J_z_pose;
  observe_landmark(p.pose, p.landmark_m, &J_z_pose, nullptr);
  auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return observe_landmark(Pose2(x), p.landmark_m);
  };
  EXPECT_TRUE(jacobians_match(J_z_pose, numeric_jacobian(f, p.pose, kZOut)));
}

TEST_P(ModelJacobians, ObserveLandmarkJ_z_landmark) {
  const ModelPoint& p = GetParam();
  Eigen::Matrix2d J_z_landmark;
  observe_landmark(p.pose, p.landmark_m, nullptr, &J_z_landmark);
  auto f = [&](const Eigen::VectorXd& m) -> Eigen::VectorXd {
    return observe_landmark(p.pose, Eigen::Vector2d(m));
  };
  EXPECT_TRUE(jacobians_match(J_z_landmark, numeric_jacobian(f, p.landmark_m, kZOut)));
}

TEST_P(ModelJacobians, LandmarkFromSightingJ_m_pose) {
  const ModelPoint& p = GetParam();
  Eigen::Matrix<double, 2, 3> J_m_pose;
  landmark_from_sighting(p.pose, p.z, &J_m_pose, nullptr);
  auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return landmark_from_sighting(Pose2(x), p.z);
  };
  EXPECT_TRUE(jacobians_match(J_m_pose, numeric_jacobian(f, p.pose)));
}

TEST_P(ModelJacobians, LandmarkFromSightingJ_m_z) {
  const ModelPoint& p = GetParam();
  Eigen::Matrix2d J_m_z;
  landmark_from_sighting(p.pose, p.z, nullptr, &J_m_z);
  auto f = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
    return landmark_from_sighting(p.pose, Eigen::Vector2d(z));
  };
  EXPECT_TRUE(jacobians_match(J_m_z, numeric_jacobian(f, p.z)));
}

TEST_P(ModelJacobians, OptionalOutputsDoNotChangeTheValues) {
  const ModelPoint& p = GetParam();
  Eigen::Matrix<double, 2, 3> J23;
  Eigen::Matrix2d J22;
  EXPECT_EQ(observe_landmark(p.pose, p.landmark_m),
            observe_landmark(p.pose, p.landmark_m, &J23, &J22));
  EXPECT_EQ(landmark_from_sighting(p.pose, p.z), landmark_from_sighting(p.pose, p.z, &J23, &J22));
}

INSTANTIATE_TEST_SUITE_P(Points, ModelJacobians, ::testing::ValuesIn(model_points()),
                         [](const ::testing::TestParamInfo<ModelPoint>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace slamlab
