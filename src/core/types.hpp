#pragma once

#include <Eigen/Core>
#include <vector>

namespace slamlab {

// Robot pose (x_m, y_m, theta_rad) in the world frame; theta wrapped to (-pi, pi].
using Pose2 = Eigen::Vector3d;

// A control u held constant over one control period: two numbers whose meaning is the motion
// model's (core/motion_model.hpp). Unicycle: velocity command (v [m/s], omega [rad/s]). Car:
// v_mps is the encoder speed [m/s] and omega_radps the steering angle [rad].
struct Control {
  double v_mps = 0.0;
  double omega_radps = 0.0;
};

// One range-bearing sighting in the robot frame. landmark_id is the identity the sensor
// reports (tau in docs/models.md, Sensing); signature is the landmark's class, 0 when unknown.
struct Sighting {
  int landmark_id = 0;
  double range_m = 0.0;
  double bearing_rad = 0.0;
  int signature = 0;
};

// A point landmark of the world (true map, or the known map given to a localizer).
struct Landmark {
  int id = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  int signature = 0;
};

// What an estimator reports of one mapped landmark.
struct LandmarkEstimate {
  int id = 0;
  Eigen::Vector2d mean_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov_m2 = Eigen::Matrix2d::Zero();
  int observations = 0;  // sightings used so far, including the one that initialized it
};

using Scan = std::vector<Sighting>;

}  // namespace slamlab
