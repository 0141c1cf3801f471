#include "scenario/scenario_sections.hpp"

#include <algorithm>
#include <limits>
#include <map>

#include "io/input_checks.hpp"

namespace slamlab::scenario_input {
namespace {

const std::vector<std::string> kLandmarkKeys = {"id", "x", "y", "signature"};
const std::vector<std::string> kPathKeys = {"waypoints", "tolerance", "loops"};

}  // namespace

std::vector<Landmark> read_landmarks(const JsonReader& reader, const json& list) {
  const std::string element_shape =
      "an [x, y] pair in m or an object {\"id\", \"x\", \"y\", \"signature\"}";
  if (!list.is_array()) {
    reader.fail("landmarks",
                "a list of [x, y] pairs or {\"id\", \"x\", \"y\", \"signature\"} objects", list);
  }
  if (list.size() > input_checks::kMaxLandmarks) {
    reader.fail_text("landmarks",
                     "at most " + std::to_string(input_checks::kMaxLandmarks) + " landmarks",
                     std::to_string(list.size()));
  }
  std::vector<Landmark> out;
  std::map<int, std::size_t> index_of_id;
  const int int_max = std::numeric_limits<int>::max();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& item = list[i];
    const std::string path = index("landmarks", i);
    Landmark landmark;
    landmark.id = static_cast<int>(std::min<std::size_t>(i + 1, static_cast<std::size_t>(int_max)));
    std::string id_path = path;  // where the id came from, for the duplicate message
    if (item.is_array()) {
      const Eigen::VectorXd p =
          reader.vector(item, path, 2, "an [x, y] pair in m", input_checks::kCoordinateRule,
                        input_checks::coordinate_in_range);
      landmark.x_m = p(0);
      landmark.y_m = p(1);
    } else if (item.is_object()) {
      reader.check_object(item, path, kLandmarkKeys, element_shape);
      if (const json* id = find(item, "id")) {
        id_path = join(path, "id");
        landmark.id = reader.integer(*id, id_path, "an integer >= 0", 0, int_max);
      }
      const json* x = find(item, "x");
      if (!x) reader.missing(join(path, "x"), "a number, m");
      landmark.x_m = reader.number(*x, join(path, "x"), input_checks::kCoordinateRule,
                                   input_checks::coordinate_in_range);
      const json* y = find(item, "y");
      if (!y) reader.missing(join(path, "y"), "a number, m");
      landmark.y_m = reader.number(*y, join(path, "y"), input_checks::kCoordinateRule,
                                   input_checks::coordinate_in_range);
      if (const json* signature = find(item, "signature")) {
        landmark.signature =
            reader.integer(*signature, join(path, "signature"), "an integer >= 0", 0, int_max);
      }
    } else {
      reader.fail(path, element_shape, item);
    }
    const auto [it, inserted] = index_of_id.emplace(landmark.id, i);
    if (!inserted) {
      reader.fail_text(id_path, "a landmark id not used before",
                       std::to_string(landmark.id) + ", the id of " +
                           index("landmarks", it->second) + " as well");
    }
    out.push_back(landmark);
  }
  return out;
}

void read_path(const JsonReader& reader, const json& path, PathOptions* out) {
  reader.check_object(path, "path", kPathKeys, "an object with waypoints");
  const std::string shape = "a non-empty list of [x, y] pairs in m";
  const json* waypoints = find(path, "waypoints");
  if (!waypoints) reader.missing("path.waypoints", shape);
  if (!waypoints->is_array() || waypoints->empty()) {
    reader.fail("path.waypoints", shape, *waypoints);
  }
  if (waypoints->size() > input_checks::kMaxWaypoints) {
    reader.fail_text("path.waypoints",
                     "at most " + std::to_string(input_checks::kMaxWaypoints) + " waypoints",
                     std::to_string(waypoints->size()));
  }
  out->waypoints_m.clear();
  for (std::size_t i = 0; i < waypoints->size(); ++i) {
    const Eigen::VectorXd p =
        reader.vector((*waypoints)[i], index("path.waypoints", i), 2, "an [x, y] pair in m",
                      input_checks::kCoordinateRule, input_checks::coordinate_in_range);
    out->waypoints_m.emplace_back(p(0), p(1));
  }
  if (const json* tolerance = find(path, "tolerance")) {
    out->tolerance_m = reader.number(*tolerance, "path.tolerance", "a number > 0", positive);
  }
  if (const json* loops = find(path, "loops")) {
    out->loops = reader.integer(*loops, "path.loops",
                                "an integer from 1 to " + std::to_string(input_checks::kMaxLoops),
                                1, input_checks::kMaxLoops);
  }
}
}  // namespace slamlab::scenario_input
