#include "replay/slamlab_log.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <limits>

#include "core/angles.hpp"
#include "record/number_text.hpp"
#include "replay/input_error.hpp"
#include "replay/text_lines.hpp"

namespace slamlab {

namespace {

using replay_detail::expect_columns;
using replay_detail::parse_double;
using replay_detail::parse_int;
using replay_detail::TextLine;

constexpr const char* kMagic = "slamlab-log";
constexpr int kVersion = 1;

template <typename Matrix>
Matrix parse_matrix(const std::string& path, const TextLine& l) {
  Matrix m;
  expect_columns(path, l, 1 + static_cast<std::size_t>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      m(r, c) = parse_double(path, l, 1 + static_cast<std::size_t>(r * m.cols() + c));
  return m;
}

std::uint64_t parse_seed(const std::string& path, const TextLine& l, std::size_t column) {
  const std::string& f = l.fields.at(column);
  std::uint64_t value = 0;
  auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), value);
  if (ec != std::errc() || end != f.data() + f.size()) {
    throw ReplayInputError(
        path, l.number,
        "column " + std::to_string(column + 1) + ": '" + f + "' is not an integer >= 0");
  }
  return value;
}

template <typename Event>
void stable_sort_by_time(std::vector<Event>* events) {
  std::stable_sort(events->begin(), events->end(),
                   [](const Event& a, const Event& b) { return a.t_s < b.t_s; });
}

}  // namespace

ReplayInput read_slamlab_log(const std::string& path) {
  const std::string text = replay_detail::read_text_file(path);
  const std::vector<TextLine> lines = replay_detail::split_lines(text);
  if (lines.empty() || lines.front().fields.front() != kMagic) {
    throw ReplayInputError(path, lines.empty() ? 0 : lines.front().number,
                           std::string("not a slamlab log: the first line must be '") + kMagic +
                               " " + std::to_string(kVersion) + "'");
  }
  expect_columns(path, lines.front(), 2);
  if (parse_int(path, lines.front(), 1) != kVersion) {
    throw ReplayInputError(
        path, lines.front().number,
        "unsupported log version (this program reads version " + std::to_string(kVersion) + ")");
  }

  ReplayInput log;
  log.source_path = path;
  log.name = "log";
  NoiseModel noise;
  bool has_noise = false;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const TextLine& l = lines[i];
    const std::string_view key = l.fields.front();
    if (key == "u") {
      expect_columns(path, l, 4);
      log.controls.push_back(
          {parse_double(path, l, 1), Control{parse_double(path, l, 2), parse_double(path, l, 3)}});
    } else if (key == "z") {
      expect_columns(path, l, 5);
      SightingEvent e;
      e.t_s = parse_double(path, l, 1);
      e.z.landmark_id = parse_int(path, l, 2);
      e.z.range_m = parse_double(path, l, 3);
      e.z.bearing_rad = parse_double(path, l, 4);
      log.sightings.push_back(e);
    } else if (key == "x") {
      expect_columns(path, l, 5);
      log.truth.push_back(
          {parse_double(path, l, 1),
           Pose2(parse_double(path, l, 2), parse_double(path, l, 3), parse_double(path, l, 4))});
    } else if (key == "landmark") {
      expect_columns(path, l, 4);
      Landmark m;
      m.id = parse_int(path, l, 1);
      m.x_m = parse_double(path, l, 2);
      m.y_m = parse_double(path, l, 3);
      log.landmarks.push_back(m);
    } else if (key == "end") {
      expect_columns(path, l, 2);
      log.end_s = parse_double(path, l, 1);
    } else if (key == "name") {
      expect_columns(path, l, 2);
      log.name = std::string(l.fields[1]);
    } else if (key == "seed") {
      expect_columns(path, l, 2);
      log.seed = parse_seed(path, l, 1);
    } else if (key == "mode") {
      expect_columns(path, l, 2);
      if (l.fields[1] == "slam") {
        log.problem = Problem::kSlam;
      } else if (l.fields[1] == "localization") {
        log.problem = Problem::kLocalization;
      } else {
        throw ReplayInputError(path, l.number, "mode must be 'localization' or 'slam'");
      }
    } else if (key == "initial_pose") {
      log.initial_pose = parse_matrix<Eigen::Vector3d>(path, l);
    } else if (key == "initial_cov") {
      log.initial_cov = parse_matrix<Eigen::Matrix3d>(path, l);
    } else if (key == "control_cov") {
      noise.control_cov = parse_matrix<Eigen::Matrix2d>(path, l);
      has_noise = true;
    } else if (key == "process_cov") {
      noise.process_cov = parse_matrix<Eigen::Matrix3d>(path, l);
      has_noise = true;
    } else if (key == "sensor_cov") {
      noise.sensor_cov = parse_matrix<Eigen::Matrix2d>(path, l);
      has_noise = true;
    } else if (key == "unscented") {
      const Eigen::Vector3d p = parse_matrix<Eigen::Vector3d>(path, l);
      log.unscented = UnscentedParams{p(0), p(1), p(2)};
    } else {
      throw ReplayInputError(path, l.number, "unknown keyword '" + std::string(key) + "'");
    }
  }
  if (log.controls.empty()) throw ReplayInputError(path, 0, "no control events ('u' lines)");
  if (has_noise) log.noise = noise;
  // Events may come in any order; equal times keep the order of the file.
  stable_sort_by_time(&log.controls);
  stable_sort_by_time(&log.sightings);
  stable_sort_by_time(&log.truth);
  log.notes = {{"log", path}};
  return log;
}

std::string slamlab_log_text(const ReplayInput& log) {
  std::string out;
  out.reserve(64 * (log.controls.size() + log.sightings.size() + log.truth.size()) + 1024);
  auto num = [](double v) { return format_double(v); };
  auto line = [&](const std::string& key, const auto& matrix) {
    out += key;
    for (Eigen::Index r = 0; r < matrix.rows(); ++r)
      for (Eigen::Index c = 0; c < matrix.cols(); ++c) out += " " + num(matrix(r, c));
    out += "\n";
  };
  out += std::string(kMagic) + " " + std::to_string(kVersion) + "\n";
  out +=
      "# slamlab log (src/replay/README.md): u T V OMEGA = command held from T; "
      "z T ID RANGE BEARING = sighting at T; x T X Y THETA = true pose at T\n";
  if (!log.name.empty()) out += "name " + log.name + "\n";
  if (log.seed) out += "seed " + std::to_string(*log.seed) + "\n";
  if (log.problem)
    out += std::string("mode ") + (*log.problem == Problem::kSlam ? "slam" : "localization") + "\n";
  if (log.initial_pose) line("initial_pose", *log.initial_pose);
  if (log.initial_cov) line("initial_cov", *log.initial_cov);
  if (log.noise) {
    line("control_cov", log.noise->control_cov);
    line("process_cov", log.noise->process_cov);
    line("sensor_cov", log.noise->sensor_cov);
  }
  if (log.unscented) {
    line("unscented",
         Eigen::Vector3d(log.unscented->alpha, log.unscented->beta, log.unscented->kappa));
  }
  for (const Landmark& l : log.landmarks) {
    out += "landmark " + std::to_string(l.id) + " " + num(l.x_m) + " " + num(l.y_m) + "\n";
  }
  // Events merged in time order; at equal times: truth, command, sightings.
  std::size_t c = 0, z = 0, x = 0;
  const double inf = std::numeric_limits<double>::infinity();
  while (c < log.controls.size() || z < log.sightings.size() || x < log.truth.size()) {
    const double tc = c < log.controls.size() ? log.controls[c].t_s : inf;
    const double tz = z < log.sightings.size() ? log.sightings[z].t_s : inf;
    const double tx = x < log.truth.size() ? log.truth[x].t_s : inf;
    if (tx <= tc && tx <= tz) {
      const TruthSample& s = log.truth[x++];
      out += "x " + num(s.t_s) + " " + num(s.pose(0)) + " " + num(s.pose(1)) + " " +
             num(s.pose(2)) + "\n";
    } else if (tc <= tz) {
      const ControlEvent& e = log.controls[c++];
      out += "u " + num(e.t_s) + " " + num(e.u.v_mps) + " " + num(e.u.omega_radps) + "\n";
    } else {
      const SightingEvent& e = log.sightings[z++];
      out += "z " + num(e.t_s) + " " + std::to_string(e.z.landmark_id) + " " + num(e.z.range_m) +
             " " + num(e.z.bearing_rad) + "\n";
    }
  }
  if (log.end_s) out += "end " + num(*log.end_s) + "\n";
  return out;
}

ReplayInput log_from_record(const RunRecord& record, const EstimatorSetup& setup) {
  ReplayInput log;
  log.name = record.scenario_name.empty() ? "log" : record.scenario_name;
  log.problem = setup.problem;
  log.seed = record.seed;
  log.initial_pose = setup.initial_pose;
  log.initial_cov = setup.initial_cov;
  log.noise = setup.noise;
  log.unscented = setup.unscented;
  log.landmarks = record.true_landmarks;
  if (log.landmarks.empty()) log.landmarks = setup.known_map;
  const std::size_t n = record.t_s.size();
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) log.controls.push_back({record.t_s[k - 1], record.command[k]});
    for (const Sighting& o : record.scan[k]) log.sightings.push_back({record.t_s[k], o});
    if (record.has_truth) log.truth.push_back({record.t_s[k], record.true_pose[k]});
  }
  if (n > 0) log.end_s = record.t_s.back();
  return log;
}

}  // namespace slamlab
