#include "core/motion_model.hpp"

#include <cmath>

#include "core/angles.hpp"

namespace slamlab {

Pose2 motion_step(const Pose2& pose, const Control& u, double dt_s, Eigen::Matrix3d* J_f_pose,
                  Eigen::Matrix<double, 3, 2>* J_f_u) {
  // The model moves along the heading reached at the end of the step.
  const double heading_end_rad = pose(2) + u.omega_radps * dt_s;
  const double c = std::cos(heading_end_rad);
  const double s = std::sin(heading_end_rad);
  const double distance_m = u.v_mps * dt_s;

  Pose2 next;
  next << pose(0) + distance_m * c, pose(1) + distance_m * s, wrap_angle(heading_end_rad);

  if (J_f_pose) {
    *J_f_pose << 1.0, 0.0, -distance_m * s,  //
        0.0, 1.0, distance_m * c,            //
        0.0, 0.0, 1.0;
  }
  if (J_f_u) {
    *J_f_u << dt_s * c, -distance_m * dt_s * s,  //
        dt_s * s, distance_m * dt_s * c,         //
        0.0, dt_s;
  }
  return next;
}

Pose2 CarModel::step(const Pose2& pose, const Control& u, double dt_s, Eigen::Matrix3d* J_f_pose,
                     Eigen::Matrix<double, 3, 2>* J_f_u) const {
  const double L = g_.wheelbase_m;
  const double a = g_.laser_forward_m;
  const double b = g_.laser_left_m;
  const double tan_steer = std::tan(u.omega_radps);
  const double sec2_steer = 1.0 + tan_steer * tan_steer;
  const double denom = 1.0 - tan_steer * g_.encoder_offset_m / L;
  const double v_c = u.v_mps / denom;    // axle-centre speed [m/s]
  const double k = v_c * tan_steer / L;  // heading rate [rad/s]
  const double c = std::cos(pose(2));
  const double s = std::sin(pose(2));
  const double lever_x = a * s + b * c;  // -(d/dphi of the laser's x offset)
  const double lever_y = a * c - b * s;

  Pose2 next;
  next << pose(0) + dt_s * (v_c * c - k * lever_x), pose(1) + dt_s * (v_c * s + k * lever_y),
      wrap_angle(pose(2) + dt_s * k);

  if (J_f_pose) {
    // d lever_x / dphi = lever_y, d lever_y / dphi = -lever_x.
    *J_f_pose << 1.0, 0.0, dt_s * (-v_c * s - k * lever_y),  //
        0.0, 1.0, dt_s * (v_c * c - k * lever_x),            //
        0.0, 0.0, 1.0;
  }
  if (J_f_u) {
    const double dvc_dve = 1.0 / denom;
    const double dk_dve = tan_steer / (L * denom);
    const double dvc_dsteer = u.v_mps * (g_.encoder_offset_m / L) * sec2_steer / (denom * denom);
    const double dk_dsteer = (dvc_dsteer * tan_steer + v_c * sec2_steer) / L;
    *J_f_u << dt_s * (dvc_dve * c - dk_dve * lever_x),
        dt_s * (dvc_dsteer * c - dk_dsteer * lever_x), dt_s * (dvc_dve * s + dk_dve * lever_y),
        dt_s * (dvc_dsteer * s + dk_dsteer * lever_y), dt_s * dk_dve, dt_s * dk_dsteer;
  }
  return next;
}

std::optional<std::string> car_geometry_problem(const CarGeometry& g) {
  const double values[] = {g.wheelbase_m, g.encoder_offset_m, g.laser_forward_m, g.laser_left_m,
                           g.max_steering_rad};
  for (double v : values) {
    if (!std::isfinite(v)) return "every car parameter must be a finite number";
  }
  if (!(g.wheelbase_m > 0.0)) return "the wheelbase must be positive";
  if (!(g.max_steering_rad > 0.0 && g.max_steering_rad < 1.5)) {
    return "the steering limit must be in (0, 1.5) rad";
  }
  // v_c = v_e / (1 - tan(alpha) H / L) must stay finite over the steering range.
  if (std::tan(g.max_steering_rad) * std::abs(g.encoder_offset_m) / g.wheelbase_m >= 0.9) {
    return "the encoder offset must be below 0.9 L / tan(steering limit)";
  }
  return std::nullopt;
}

std::shared_ptr<const MotionModel> unicycle_model() {
  static const std::shared_ptr<const MotionModel> model = std::make_shared<UnicycleModel>();
  return model;
}

}  // namespace slamlab
