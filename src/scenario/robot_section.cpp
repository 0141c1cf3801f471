#include "scenario/scenario_sections.hpp"

#include <cmath>

#include "core/angles.hpp"
#include "core/motion_model.hpp"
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
                                             "process_noise_cov",
                                             "model",
                                             "wheelbase",
                                             "encoder_offset",
                                             "laser_offset",
                                             "max_steering"};
const std::vector<std::string> kCarKeys = {"wheelbase", "encoder_offset", "laser_offset",
                                           "max_steering"};

// robot.model and, for a car, its geometry (defaults: the Victoria Park car).
void read_motion_model(const JsonReader& reader, const json& robot, RobotOptions* out) {
  std::string model = "unicycle";
  if (const json* m = find(robot, "model")) {
    model = reader.string(*m, "robot.model", "\"unicycle\" or \"car\"");
    if (model != "unicycle" && model != "car") {
      reader.fail("robot.model", "\"unicycle\" or \"car\"", *m);
    }
  }
  if (model == "unicycle") {
    for (const std::string& key : kCarKeys) {
      if (const json* v = find(robot, key)) {
        reader.fail(join("robot", key), "no value unless robot.model is \"car\"", *v);
      }
    }
    out->motion = unicycle_model();
    out->car.reset();
    return;
  }
  CarGeometry g;
  if (const json* v = find(robot, "wheelbase")) {
    g.wheelbase_m = reader.number(*v, "robot.wheelbase", "a number > 0 (m)", positive);
  }
  if (const json* v = find(robot, "encoder_offset")) {
    g.encoder_offset_m =
        reader.number(*v, "robot.encoder_offset", "a number >= 0 (m)", non_negative);
  }
  if (const json* v = find(robot, "laser_offset")) {
    const Eigen::VectorXd ab =
        reader.vector(*v, "robot.laser_offset", 2, "[forward, left] in m", "a number within 100 m",
                      [](double x) { return std::abs(x) <= 100.0; });
    g.laser_forward_m = ab(0);
    g.laser_left_m = ab(1);
  }
  if (const json* v = find(robot, "max_steering")) {
    g.max_steering_rad = reader.number(*v, "robot.max_steering", "a number in (0, 1.5) rad",
                                       [](double x) { return x > 0.0 && x < 1.5; });
  }
  if (const auto why = car_geometry_problem(g)) {
    reader.fail_text("robot.encoder_offset", "a car the model can drive (" + *why + ")",
                     std::to_string(g.encoder_offset_m));
  }
  out->car = g;
  out->motion = std::make_shared<CarModel>(g);
}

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
  read_motion_model(reader, robot, out);
}
}  // namespace slamlab::scenario_input
