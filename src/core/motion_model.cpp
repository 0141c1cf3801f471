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

}  // namespace slamlab
