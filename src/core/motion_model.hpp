#pragma once

#include <Eigen/Core>

#include "core/types.hpp"

namespace slamlab {

// The velocity motion model (docs/models.md, Motion):
//   x' = x + v dt cos(theta + omega dt),  y' = y + v dt sin(theta + omega dt),
//   theta' = theta + omega dt (wrapped).
// J_f_pose is G (3x3), J_f_u is V (3x2, with respect to (v, omega)). Either may be null.
Pose2 motion_step(const Pose2& pose, const Control& u, double dt_s,
                  Eigen::Matrix3d* J_f_pose = nullptr,
                  Eigen::Matrix<double, 3, 2>* J_f_u = nullptr);

}  // namespace slamlab
