#pragma once

#include <Eigen/Core>

#include "core/types.hpp"

namespace slamlab {

// The range-bearing model (docs/models.md, Sensing): z = (r, phi) with r = |m - p| and
// phi = atan2(my - y, mx - x) - theta, wrapped. J_z_pose is 2x3, J_z_landmark 2x2.
// Undefined at r = 0 (the Jacobians divide by r): callers never observe a landmark
// at the robot's centre.
Eigen::Vector2d observe_landmark(const Pose2& pose, const Eigen::Vector2d& landmark_m,
                                 Eigen::Matrix<double, 2, 3>* J_z_pose = nullptr,
                                 Eigen::Matrix2d* J_z_landmark = nullptr);

// Inverse sensor model: the landmark position that z = (r, phi) seen from pose implies.
// J_m_pose is 2x3, J_m_z 2x2; used to add a landmark to the SLAM state.
Eigen::Vector2d landmark_from_sighting(const Pose2& pose, const Eigen::Vector2d& z,
                                       Eigen::Matrix<double, 2, 3>* J_m_pose = nullptr,
                                       Eigen::Matrix2d* J_m_z = nullptr);

}  // namespace slamlab
