#include "sim/controller.hpp"

#include <algorithm>
#include <cmath>

#include "core/angles.hpp"

namespace slamlab {

WaypointController::WaypointController(const PathOptions& path, double speed_mps,
                                       double max_turn_rate_radps,
                                       const std::optional<CarGeometry>& car)
    : path_(path), speed_mps_(speed_mps), max_turn_rate_radps_(max_turn_rate_radps), car_(car) {
  done_ = path_.waypoints_m.empty() || path_.loops < 1;
}

std::optional<Control> WaypointController::command(const Pose2& pose, double dt_s) {
  // Several waypoints may lie within tolerance at once: skip all of them. Once a whole lap
  // has been skipped every waypoint is within tolerance, and so are all the laps left: the
  // path is done, after at most one lap's worth of checks however many loops remain.
  const std::size_t count = path_.waypoints_m.size();
  for (std::size_t skipped = 0; !done_; ++skipped) {
    if (skipped == count) {
      loop_ = path_.loops;
      done_ = true;
      break;
    }
    const Eigen::Vector2d& target = path_.waypoints_m[static_cast<std::size_t>(index_)];
    if ((target - pose.head<2>()).norm() > path_.tolerance_m) break;
    if (++index_ == static_cast<int>(count)) {
      index_ = 0;
      if (++loop_ == path_.loops) done_ = true;
    }
  }
  if (done_) return std::nullopt;
  const Eigen::Vector2d to_target =
      path_.waypoints_m[static_cast<std::size_t>(index_)] - pose.head<2>();
  const double heading_error_rad = angle_diff(std::atan2(to_target.y(), to_target.x()), pose(2));
  if (car_) {
    const double L = car_->wheelbase_m;
    const double limit_rad =
        std::min(car_->max_steering_rad, std::atan(max_turn_rate_radps_ * L / speed_mps_));
    // A waypoint behind the car: full lock toward it (sin(eta) would steer ever less).
    const double steer_rad =
        std::abs(heading_error_rad) >= 0.5 * kPi
            ? std::copysign(limit_rad, heading_error_rad)
            : std::atan(2.0 * L * std::sin(heading_error_rad) / to_target.norm());
    return Control{speed_mps_, std::clamp(steer_rad, -limit_rad, limit_rad)};
  }
  const double omega =
      std::clamp(heading_error_rad / dt_s, -max_turn_rate_radps_, max_turn_rate_radps_);
  return Control{speed_mps_, omega};
}

}  // namespace slamlab
