#pragma once

#include <optional>

#include "core/types.hpp"
#include "sim/simulation.hpp"

namespace slamlab {

// The lab exercise's waypoint follower: constant forward speed, steering toward the current
// waypoint with the angular speed that would face it within one period, limited to
// max_turn_rate. A waypoint within tolerance is reached and the next one becomes current;
// after the last, the list starts again until it has been driven `loops` times.
// Given a car, it steers instead by pure pursuit (Coulter 1992): the steering angle
// atan(2 L sin(eta) / d) that puts the car on the arc through the waypoint (eta its bearing
// from the heading, d its distance), limited to the car's steering limit and to the angle
// whose turn rate v tan(alpha) / L is max_turn_rate; the command is (speed, steering angle).
class WaypointController {
 public:
  WaypointController(const PathOptions& path, double speed_mps, double max_turn_rate_radps,
                     const std::optional<CarGeometry>& car = std::nullopt);

  // The command for the next period from the given pose; empty once the path is done.
  std::optional<Control> command(const Pose2& pose, double dt_s);

  bool done() const { return done_; }
  int current_waypoint() const { return index_; }
  int completed_loops() const { return loop_; }

 private:
  PathOptions path_;
  double speed_mps_;
  double max_turn_rate_radps_;
  std::optional<CarGeometry> car_;
  int index_ = 0;
  int loop_ = 0;
  bool done_ = false;
};

}  // namespace slamlab
