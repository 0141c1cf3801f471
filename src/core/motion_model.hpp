#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "core/types.hpp"

namespace slamlab {

// The velocity motion model (docs/models.md, Motion):
//   x' = x + v dt cos(theta + omega dt),  y' = y + v dt sin(theta + omega dt),
//   theta' = theta + omega dt (wrapped).
// J_f_pose is G (3x3), J_f_u is V (3x2, with respect to (v, omega)). Either may be null.
Pose2 motion_step(const Pose2& pose, const Control& u, double dt_s,
                  Eigen::Matrix3d* J_f_pose = nullptr,
                  Eigen::Matrix<double, 3, 2>* J_f_u = nullptr);

// How a robot's pose moves under one control held over dt: the part every estimator and the
// simulator are given, so a filter runs with any model without a copy of its code. What the two
// numbers of Control mean is the model's (see each model), and so is the unit of the control
// covariance M (NoiseModel::control_cov is on those two numbers).
class MotionModel {
 public:
  virtual ~MotionModel() = default;
  virtual std::string name() const = 0;
  // The pose after dt, with the Jacobians of exactly this step (either may be null).
  virtual Pose2 step(const Pose2& pose, const Control& u, double dt_s,
                     Eigen::Matrix3d* J_f_pose = nullptr,
                     Eigen::Matrix<double, 3, 2>* J_f_u = nullptr) const = 0;
};

// motion_step: u = (v [m/s], omega [rad/s]); the pose is the robot's centre.
class UnicycleModel final : public MotionModel {
 public:
  std::string name() const override { return "unicycle"; }
  Pose2 step(const Pose2& pose, const Control& u, double dt_s, Eigen::Matrix3d* J_f_pose = nullptr,
             Eigen::Matrix<double, 3, 2>* J_f_u = nullptr) const override {
    return motion_step(pose, u, dt_s, J_f_pose, J_f_u);
  }
};

// The car (Ackermann) model of the Victoria Park data set (Guivant and Nebot 2001): wheelbase
// L, speed encoder on the rear left wheel H from the axle centre, laser a ahead of the rear
// axle and b to its left. The pose is the laser's (x, y, phi); u.v_mps is the encoder speed
// v_e [m/s] and u.omega_radps holds the steering angle alpha [rad] (not a rate). With
// v_c = v_e / (1 - tan(alpha) H / L) and k = v_c tan(alpha) / L [rad/s]:
//   x'   = x + dt (v_c cos(phi) - k (a sin(phi) + b cos(phi)))
//   y'   = y + dt (v_c sin(phi) + k (a cos(phi) - b sin(phi)))
//   phi' = phi + dt k (wrapped)
// the Euler step of the data set's equations (the step the filters of the literature take, at
// 40 Hz there); the Jacobians are those of this step.
struct CarGeometry {
  double wheelbase_m = 2.83;       // L
  double encoder_offset_m = 0.76;  // H
  double laser_forward_m = 3.78;   // a
  double laser_left_m = 0.50;      // b
  double max_steering_rad = 0.6;   // the simulator's steering limit; the step itself takes any
};

class CarModel final : public MotionModel {
 public:
  explicit CarModel(const CarGeometry& geometry) : g_(geometry) {}
  std::string name() const override { return "car"; }
  Pose2 step(const Pose2& pose, const Control& u, double dt_s, Eigen::Matrix3d* J_f_pose = nullptr,
             Eigen::Matrix<double, 3, 2>* J_f_u = nullptr) const override;
  const CarGeometry& geometry() const { return g_; }

 private:
  CarGeometry g_;
};

// The reason a geometry cannot make a car model (non-positive wheelbase, encoder at or beyond
// L / tan(max steering), a non-finite number), or nullopt when it can.
std::optional<std::string> car_geometry_problem(const CarGeometry& geometry);

// One shared unicycle model: the default of EstimatorSetup and of the simulator.
std::shared_ptr<const MotionModel> unicycle_model();

}  // namespace slamlab
