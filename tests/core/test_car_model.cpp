// The car (Ackermann) motion model of the Victoria Park data set: values by hand (straight
// line, the instant centre of a steady turn, the encoder's offset), both analytic Jacobians
// against central differences over random points, and the unicycle model as an object.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/angles.hpp"
#include "core/motion_model.hpp"
#include "core/random.hpp"
#include "support/numeric_jacobian.hpp"

namespace slamlab {
namespace {

using testing::jacobians_match;
using testing::numeric_jacobian;

const std::vector<bool> kPoseOut{false, false, true};  // phi' is an angle

TEST(CarModel, StraightAheadMovesTheEncoderDistanceAlongTheHeading) {
  const CarModel car{CarGeometry{}};
  const Pose2 next = car.step(Pose2(1.0, 2.0, 0.3), Control{4.0, 0.0}, 0.025);
  EXPECT_NEAR(next(0), 1.0 + 0.1 * std::cos(0.3), 1e-15);
  EXPECT_NEAR(next(1), 2.0 + 0.1 * std::sin(0.3), 1e-15);
  EXPECT_EQ(next(2), 0.3);
}

TEST(CarModel, SteadyTurnCirclesTheInstantCentreAtTheLasersRadius) {
  // The rear axle turns on radius R = L / tan(alpha) about a centre R to its left; the laser,
  // (a, b) from the axle in the car's frame, stays at distance sqrt(a^2 + (R - b)^2) from it.
  CarGeometry g;
  const CarModel car{g};
  const double steer = 0.2;
  const double R = g.wheelbase_m / std::tan(steer);
  const Eigen::Vector2d centre(-g.laser_forward_m, R - g.laser_left_m);  // laser at origin, phi 0
  const double radius = std::hypot(g.laser_forward_m, R - g.laser_left_m);
  Pose2 pose = Pose2::Zero();
  const double dt = 1e-4;  // small Euler steps follow the continuous model closely
  double max_error_m = 0.0;
  for (int k = 0; k < 100000; ++k) {  // 10 s at 3 m/s: over a third of the circle
    pose = car.step(pose, Control{3.0, steer}, dt);
    max_error_m = std::max(max_error_m, std::abs((pose.head<2>() - centre).norm() - radius));
  }
  EXPECT_LT(max_error_m, 1e-3);
  // Heading rate v_c tan(alpha) / L with the encoder's speed scaled to the axle centre.
  const double v_c = 3.0 / (1.0 - std::tan(steer) * g.encoder_offset_m / g.wheelbase_m);
  EXPECT_NEAR(pose(2), wrap_angle(10.0 * v_c * std::tan(steer) / g.wheelbase_m), 1e-9);
}

TEST(CarModel, EncoderOffsetMakesTheAxleFasterTurningLeft) {
  CarGeometry g;
  g.laser_forward_m = 0.0;
  g.laser_left_m = 0.0;
  const CarModel car{g};
  // With the laser on the axle centre the distance moved is v_c dt exactly.
  const Pose2 next = car.step(Pose2::Zero(), Control{2.0, 0.3}, 0.5);
  const double v_c = 2.0 / (1.0 - std::tan(0.3) * 0.76 / 2.83);
  EXPECT_NEAR(next.head<2>().norm(), v_c * 0.5, 1e-12);
  EXPECT_GT(v_c, 2.0);  // the left rear wheel is on the inside of a left turn
}

TEST(CarModel, JacobiansDoNotChangeTheStep) {
  const CarModel car{CarGeometry{}};
  const Pose2 pose(3.0, -1.0, 2.9);
  const Control u{5.0, -0.35};
  Eigen::Matrix3d J_f_pose;
  Eigen::Matrix<double, 3, 2> J_f_u;
  EXPECT_EQ(car.step(pose, u, 0.025), car.step(pose, u, 0.025, &J_f_pose, &J_f_u));
  EXPECT_EQ(car.step(pose, u, 0.025), car.step(pose, u, 0.025, nullptr, &J_f_u));
}

TEST(CarModel, AnalyticJacobiansMatchNumericOnesOverRandomPoints) {
  RandomStream rng(77, 0);
  for (int i = 0; i < 200; ++i) {
    CarGeometry g;
    g.wheelbase_m = 1.0 + 3.0 * rng.uniform();
    g.encoder_offset_m = 0.8 * rng.uniform();
    g.laser_forward_m = 5.0 * rng.uniform() - 1.0;
    g.laser_left_m = 2.0 * rng.uniform() - 1.0;
    const CarModel car{g};
    // Headings all around, including both sides of +-pi; speeds forward and backward.
    const Pose2 pose(20 * rng.uniform() - 10, 20 * rng.uniform() - 10,
                     i < 4 ? (i % 2 ? 1 : -1) * (kPi - 1e-9) : wrap_angle(kTwoPi * rng.uniform()));
    const Control u{12 * rng.uniform() - 2, 1.1 * rng.uniform() - 0.55};
    const double dt = 0.005 + 0.2 * rng.uniform();
    SCOPED_TRACE("point " + std::to_string(i));
    Eigen::Matrix3d J_f_pose;
    Eigen::Matrix<double, 3, 2> J_f_u;
    car.step(pose, u, dt, &J_f_pose, &J_f_u);
    auto f_pose = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      return car.step(Pose2(x), u, dt);
    };
    auto f_u = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
      return car.step(pose, Control{v(0), v(1)}, dt);
    };
    EXPECT_TRUE(jacobians_match(J_f_pose, numeric_jacobian(f_pose, pose, kPoseOut)));
    EXPECT_TRUE(jacobians_match(
        J_f_u, numeric_jacobian(f_u, Eigen::Vector2d(u.v_mps, u.omega_radps), kPoseOut)));
  }
}

TEST(CarModel, GeometryProblemsAreNamed) {
  EXPECT_FALSE(car_geometry_problem(CarGeometry{}));
  CarGeometry g;
  g.wheelbase_m = 0.0;
  EXPECT_TRUE(car_geometry_problem(g));
  g = CarGeometry{};
  g.encoder_offset_m = 10.0;  // v_c would blow up within the steering range
  ASSERT_TRUE(car_geometry_problem(g));
  EXPECT_NE(car_geometry_problem(g)->find("encoder offset"), std::string::npos);
  g = CarGeometry{};
  g.laser_left_m = std::nan("");
  EXPECT_TRUE(car_geometry_problem(g));
}

TEST(UnicycleModel, IsMotionStepBitForBit) {
  const std::shared_ptr<const MotionModel> model = unicycle_model();
  EXPECT_EQ(model->name(), "unicycle");
  RandomStream rng(5, 0);
  for (int i = 0; i < 50; ++i) {
    const Pose2 pose(rng.uniform(), rng.uniform(), wrap_angle(kTwoPi * rng.uniform()));
    const Control u{2 * rng.uniform(), 2 * rng.uniform() - 1};
    Eigen::Matrix3d G1, G2;
    Eigen::Matrix<double, 3, 2> V1, V2;
    EXPECT_EQ(model->step(pose, u, 0.1, &G1, &V1), motion_step(pose, u, 0.1, &G2, &V2));
    EXPECT_EQ(G1, G2);
    EXPECT_EQ(V1, V2);
  }
}

}  // namespace
}  // namespace slamlab
