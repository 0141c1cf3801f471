#include "core/range_bearing.hpp"

#include <cmath>

#include "core/angles.hpp"

namespace slamlab {

Eigen::Vector2d observe_landmark(const Pose2& pose, const Eigen::Vector2d& landmark_m,
                                 Eigen::Matrix<double, 2, 3>* J_z_pose,
                                 Eigen::Matrix2d* J_z_landmark) {
  const double dx = landmark_m(0) - pose(0);
  const double dy = landmark_m(1) - pose(1);
  const double q = dx * dx + dy * dy;
  const double r = std::sqrt(q);

  Eigen::Vector2d z(r, wrap_angle(std::atan2(dy, dx) - pose(2)));
  if (J_z_pose) {
    *J_z_pose << -dx / r, -dy / r, 0.0,  //
        dy / q, -dx / q, -1.0;
  }
  if (J_z_landmark) {
    *J_z_landmark << dx / r, dy / r,  //
        -dy / q, dx / q;
  }
  return z;
}

Eigen::Vector2d landmark_from_sighting(const Pose2& pose, const Eigen::Vector2d& z,
                                       Eigen::Matrix<double, 2, 3>* J_m_pose,
                                       Eigen::Matrix2d* J_m_z) {
  const double range_m = z(0);
  const double direction_rad = pose(2) + z(1);
  const double c = std::cos(direction_rad);
  const double s = std::sin(direction_rad);

  Eigen::Vector2d m(pose(0) + range_m * c, pose(1) + range_m * s);
  if (J_m_pose) {
    *J_m_pose << 1.0, 0.0, -range_m * s,  //
        0.0, 1.0, range_m * c;
  }
  if (J_m_z) {
    *J_m_z << c, -range_m * s,  //
        s, range_m * c;
  }
  return m;
}

}  // namespace slamlab
