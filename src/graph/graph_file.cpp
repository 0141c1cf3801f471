#include "graph/graph_file.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace slamlab::graph {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream in(line);
  std::string f;
  while (in >> f) fields.push_back(f);
  return fields;
}

bool to_double(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(*value);
}

bool to_int(const std::string& text, int* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size() || v < 0 || v > 2147483647L) return false;
  *value = static_cast<int>(v);
  return true;
}

// The fields of one line after its tag: `ints` node ids, then `doubles` numbers.
struct LineReader {
  const std::string& file;
  int line_number;
  std::string* why;

  bool fail(const std::string& message) const {
    if (why) *why = file + ":" + std::to_string(line_number) + ": " + message;
    return false;
  }

  bool read(const std::vector<std::string>& fields, const char* layout, int ints, int doubles,
            std::vector<int>* id, std::vector<double>* x) const {
    const std::size_t expected = static_cast<std::size_t>(1 + ints + doubles);
    if (fields.size() != expected) {
      return fail(fields[0] + " needs " + std::to_string(expected - 1) + " fields (" + layout +
                  "), got " + std::to_string(fields.size() - 1));
    }
    id->resize(static_cast<std::size_t>(ints));
    x->resize(static_cast<std::size_t>(doubles));
    for (int i = 0; i < ints; ++i) {
      if (!to_int(fields[static_cast<std::size_t>(1 + i)], &(*id)[static_cast<std::size_t>(i)])) {
        return fail(fields[0] + " field " + std::to_string(1 + i) +
                    " must be a non-negative integer id, got '" +
                    fields[static_cast<std::size_t>(1 + i)] + "'");
      }
    }
    for (int i = 0; i < doubles; ++i) {
      const auto at = static_cast<std::size_t>(1 + ints + i);
      if (!to_double(fields[at], &(*x)[static_cast<std::size_t>(i)])) {
        return fail(fields[0] + " field " + std::to_string(at) + " must be a finite number, got '" +
                    fields[at] + "'");
      }
    }
    return true;
  }
};

Eigen::Matrix3d upper3(const double* u) {
  Eigen::Matrix3d m;
  m << u[0], u[1], u[2], u[1], u[3], u[4], u[2], u[4], u[5];
  return m;
}

Eigen::Matrix2d upper2(const double* u) {
  Eigen::Matrix2d m;
  m << u[0], u[1], u[1], u[2];
  return m;
}

template <int N>
bool positive_definite(const Eigen::Matrix<double, N, N>& m) {
  return Eigen::LLT<Eigen::Matrix<double, N, N>>(m).info() == Eigen::Success;
}

Eigen::Vector3d compose(const Eigen::Vector3d& a, const Eigen::Vector3d& delta) {
  const double c = std::cos(a(2));
  const double s = std::sin(a(2));
  return {a(0) + c * delta(0) - s * delta(1), a(1) + s * delta(0) + c * delta(1),
          std::remainder(a(2) + delta(2), 2.0 * 3.14159265358979323846)};
}

Eigen::Vector2d landmark_in_world(const Eigen::Vector3d& pose, const LandmarkEdge& e) {
  Eigen::Vector2d local = e.z;
  if (e.kind == LandmarkEdge::Kind::kRangeBearing) {
    local << e.z(0) * std::cos(e.z(1)), e.z(0) * std::sin(e.z(1));
  }
  const double c = std::cos(pose(2));
  const double s = std::sin(pose(2));
  return {pose(0) + c * local(0) - s * local(1), pose(1) + s * local(0) + c * local(1)};
}

void append_number(std::string* out, double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, " %.17g", v);
  *out += buffer;
}

}  // namespace

bool parse_g2o(std::istream& in, const std::string& file_name, PoseGraph* graph, std::string* why) {
  PoseGraph g;
  std::unordered_set<int> pose_ids, landmark_ids;
  std::string line;
  int number = 0;
  std::vector<int> id;
  std::vector<double> x;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> f = split(line);
    if (f.empty() || f[0][0] == '#') continue;
    const LineReader r{file_name, number, why};
    const std::string& tag = f[0];
    if (tag == "VERTEX_SE2") {
      if (!r.read(f, "id x y theta", 1, 3, &id, &x)) return false;
      if (pose_ids.count(id[0]) || landmark_ids.count(id[0])) {
        return r.fail("vertex id " + std::to_string(id[0]) + " is declared twice");
      }
      pose_ids.insert(id[0]);
      g.poses.push_back({id[0], Eigen::Vector3d(x[0], x[1], x[2])});
    } else if (tag == "VERTEX_XY") {
      if (!r.read(f, "id x y", 1, 2, &id, &x)) return false;
      if (pose_ids.count(id[0]) || landmark_ids.count(id[0])) {
        return r.fail("vertex id " + std::to_string(id[0]) + " is declared twice");
      }
      landmark_ids.insert(id[0]);
      g.landmarks.push_back({id[0], Eigen::Vector2d(x[0], x[1])});
    } else if (tag == "EDGE_SE2") {
      if (!r.read(
              f,
              "from to dx dy dtheta and the information's upper triangle I11 I12 I13 I22 I23 I33",
              2, 9, &id, &x)) {
        return false;
      }
      if (!pose_ids.count(id[0]) || !pose_ids.count(id[1]) || id[0] == id[1]) {
        return r.fail("EDGE_SE2 must join two different VERTEX_SE2 declared above");
      }
      OdometryEdge e{id[0], id[1], Eigen::Vector3d(x[0], x[1], x[2]), upper3(&x[3])};
      if (!positive_definite<3>(e.information)) {
        return r.fail("EDGE_SE2 information matrix is not positive definite");
      }
      g.odometry.push_back(e);
    } else if (tag == "EDGE_SE2_XY") {
      if (!r.read(f, "pose landmark dx dy and the information's upper triangle I11 I12 I22", 2, 5,
                  &id, &x)) {
        return false;
      }
      if (!pose_ids.count(id[0]) || !landmark_ids.count(id[1])) {
        return r.fail("EDGE_SE2_XY must join a VERTEX_SE2 and a VERTEX_XY declared above");
      }
      LandmarkEdge e{LandmarkEdge::Kind::kRelativeXY, id[0], id[1], Eigen::Vector2d(x[0], x[1]),
                     upper2(&x[2])};
      if (!positive_definite<2>(e.information)) {
        return r.fail("EDGE_SE2_XY information matrix is not positive definite");
      }
      g.sightings.push_back(e);
    } else {
      return r.fail("unknown tag '" + tag +
                    "' (expected VERTEX_SE2, VERTEX_XY, EDGE_SE2 or EDGE_SE2_XY)");
    }
  }
  if (g.poses.empty()) {
    if (why) *why = file_name + ": no VERTEX_SE2 line (a graph needs at least one pose)";
    return false;
  }
  *graph = std::move(g);
  return true;
}

bool parse_victoria_graph(std::istream& in, const std::string& file_name, PoseGraph* graph,
                          std::string* why) {
  PoseGraph g;
  std::unordered_map<int, std::size_t> pose_at;
  std::unordered_set<int> landmark_ids;
  std::string line;
  int number = 0;
  std::vector<int> id;
  std::vector<double> x;
  auto add_pose = [&](int pose_id, const Eigen::Vector3d& p) {
    pose_at[pose_id] = g.poses.size();
    g.poses.push_back({pose_id, p});
  };
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> f = split(line);
    if (f.empty() || f[0][0] == '#') continue;
    const LineReader r{file_name, number, why};
    if (f[0] == "ODOMETRY") {
      if (!r.read(
              f, "from to dx dy dtheta and the covariance's upper triangle c11 c12 c13 c22 c23 c33",
              2, 9, &id, &x)) {
        return false;
      }
      const Eigen::Matrix3d cov = upper3(&x[3]);
      if (!positive_definite<3>(cov)) {
        return r.fail("ODOMETRY covariance is not positive definite");
      }
      if (landmark_ids.count(id[0]) || landmark_ids.count(id[1]) || id[0] == id[1]) {
        return r.fail("ODOMETRY must join two different poses (not landmark ids)");
      }
      const Eigen::Vector3d delta(x[0], x[1], x[2]);
      if (g.poses.empty()) add_pose(id[0], Eigen::Vector3d::Zero());
      if (!pose_at.count(id[0])) {
        return r.fail("ODOMETRY from pose " + std::to_string(id[0]) +
                      ", which no earlier line reaches");
      }
      if (!pose_at.count(id[1])) add_pose(id[1], compose(g.poses[pose_at[id[0]]].pose, delta));
      g.odometry.push_back({id[0], id[1], delta, cov.inverse()});
    } else if (f[0] == "LANDMARK") {
      if (!r.read(f, "pose landmark x y and the covariance's upper triangle c11 c12 c22", 2, 5, &id,
                  &x)) {
        return false;
      }
      const Eigen::Matrix2d cov = upper2(&x[2]);
      if (!positive_definite<2>(cov)) {
        return r.fail("LANDMARK covariance is not positive definite");
      }
      if (!pose_at.count(id[0])) {
        return r.fail("LANDMARK seen from pose " + std::to_string(id[0]) +
                      ", which no earlier ODOMETRY line reaches");
      }
      if (pose_at.count(id[1])) {
        return r.fail("LANDMARK id " + std::to_string(id[1]) + " is already a pose id");
      }
      LandmarkEdge e{LandmarkEdge::Kind::kRelativeXY, id[0], id[1], Eigen::Vector2d(x[0], x[1]),
                     cov.inverse()};
      if (landmark_ids.insert(id[1]).second) {
        g.landmarks.push_back({id[1], landmark_in_world(g.poses[pose_at[id[0]]].pose, e)});
      }
      g.sightings.push_back(e);
    } else {
      return r.fail("unknown tag '" + f[0] + "' (expected ODOMETRY or LANDMARK)");
    }
  }
  if (g.poses.empty()) {
    if (why) *why = file_name + ": no ODOMETRY line (a graph needs at least one pose)";
    return false;
  }
  *graph = std::move(g);
  return true;
}

bool read_graph_file(const std::string& path, PoseGraph* graph, std::string* why) {
  std::ifstream in(path);
  if (!in) {
    if (why) *why = path + ": cannot open the graph file";
    return false;
  }
  std::string first;
  while (in >> first && first[0] == '#') {
    std::string rest;
    std::getline(in, rest);
  }
  in.clear();
  in.seekg(0);
  if (first == "ODOMETRY" || first == "LANDMARK") return parse_victoria_graph(in, path, graph, why);
  return parse_g2o(in, path, graph, why);
}

PoseGraph to_relative_xy(const PoseGraph& graph) {
  PoseGraph out = graph;
  for (LandmarkEdge& e : out.sightings) {
    if (e.kind != LandmarkEdge::Kind::kRangeBearing) continue;
    const double r = e.z(0);
    const double c = std::cos(e.z(1));
    const double s = std::sin(e.z(1));
    Eigen::Matrix2d J;
    J << c, -r * s, s, r * c;
    const Eigen::Matrix2d cov = J * e.information.inverse() * J.transpose();
    e.kind = LandmarkEdge::Kind::kRelativeXY;
    e.z << r * c, r * s;
    e.information = cov.inverse();
    e.information = 0.5 * (e.information + e.information.transpose()).eval();
  }
  return out;
}

std::string format_g2o(const PoseGraph& input) {
  const PoseGraph graph = to_relative_xy(input);
  std::string out;
  for (const PoseNode& p : graph.poses) {
    out += "VERTEX_SE2 " + std::to_string(p.id);
    for (int i = 0; i < 3; ++i) append_number(&out, p.pose(i));
    out += '\n';
  }
  for (const LandmarkNode& l : graph.landmarks) {
    out += "VERTEX_XY " + std::to_string(l.id);
    for (int i = 0; i < 2; ++i) append_number(&out, l.position_m(i));
    out += '\n';
  }
  for (const OdometryEdge& e : graph.odometry) {
    out += "EDGE_SE2 " + std::to_string(e.from) + " " + std::to_string(e.to);
    for (int i = 0; i < 3; ++i) append_number(&out, e.delta(i));
    for (int i = 0; i < 3; ++i) {
      for (int j = i; j < 3; ++j) append_number(&out, e.information(i, j));
    }
    out += '\n';
  }
  for (const LandmarkEdge& e : graph.sightings) {
    out += "EDGE_SE2_XY " + std::to_string(e.pose) + " " + std::to_string(e.landmark);
    for (int i = 0; i < 2; ++i) append_number(&out, e.z(i));
    append_number(&out, e.information(0, 0));
    append_number(&out, e.information(0, 1));
    append_number(&out, e.information(1, 1));
    out += '\n';
  }
  return out;
}

}  // namespace slamlab::graph
