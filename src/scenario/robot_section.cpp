#include "scenario/scenario_sections.hpp"

#include "core/angles.hpp"
#include "io/input_checks.hpp"

namespace slamlab::scenario_input {
namespace {

const std::vector<std::string> kRobotKeys = {"pose",
                                             "pose_std",
                                             "pose_cov",
                                             "speed",
                                             "max_turn_rate",
                                             "control_noise_std",
                                             "control_noise_cov",
                                             "process_noise_std",
                                             "process_noise_cov"};

}  // namespace

void read_robot(const JsonReader& reader, const json& robot, RobotOptions* out) {
  reader.check_object(robot, "robot", kRobotKeys,
                      "an object with at least speed and max_turn_rate");
  const std::string section = "robot";
  if (const json* pose = find(robot, "pose")) {
    const Eigen::VectorXd p =
        reader.vector(*pose, "robot.pose", 3, "[x, y, theta] in m, m, rad",
                      input_checks::kCoordinateRule, input_checks::coordinate_in_range);
    out->initial_pose = Pose2(p(0), p(1), wrap_angle(p(2)));
  }
  if (auto cov = read_std_or_cov(reader, robot, section, "pose", 3,
                                 "[sx, sy, stheta] in m, m, rad, each >= 0")) {
    out->initial_cov = *cov;
  }
  const json* speed = find(robot, "speed");
  if (!speed) reader.missing("robot.speed", "a number > 0");
  out->speed_mps = reader.number(*speed, "robot.speed", "a number > 0", positive);
  const json* turn = find(robot, "max_turn_rate");
  if (!turn) reader.missing("robot.max_turn_rate", "a number > 0");
  out->max_turn_rate_radps = reader.number(*turn, "robot.max_turn_rate", "a number > 0", positive);
  if (auto cov = read_std_or_cov(reader, robot, section, "control_noise", 2,
                                 "[sv, somega] in m/s, rad/s, each >= 0")) {
    out->control_noise_cov = *cov;
  }
  if (auto cov = read_std_or_cov(reader, robot, section, "process_noise", 3,
                                 "[sx, sy, stheta] in m, m, rad, each >= 0")) {
    out->process_noise_cov = *cov;
  }
}
}  // namespace slamlab::scenario_input
