#include "replay/slamlab_log.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <limits>
#include <map>
#include <set>

#include "core/angles.hpp"
#include "core/estimator_registry.hpp"
#include "core/motion_model.hpp"
#include "io/input_checks.hpp"
#include "record/number_text.hpp"
#include "replay/input_error.hpp"
#include "replay/text_lines.hpp"

namespace slamlab {

namespace {

using input_checks::quoted;
using replay_detail::expect_columns;
using replay_detail::parse_coordinate;
using replay_detail::parse_distance;
using replay_detail::parse_double;
using replay_detail::parse_int;
using replay_detail::TextLine;

constexpr const char* kMagic = "slamlab-log";
constexpr int kVersion = 2;
constexpr int kOldestVersion = 1;
constexpr const char* kClutter = "clutter";

template <typename Matrix>
Matrix parse_matrix(const std::string& path, const TextLine& l) {
  Matrix m;
  expect_columns(path, l, 1 + static_cast<std::size_t>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      m(r, c) = parse_double(path, l, 1 + static_cast<std::size_t>(r * m.cols() + c));
  return m;
}

// A covariance as the scenario's noise stds make one: symmetric, positive semi-definite.
template <typename Matrix>
Matrix parse_covariance(const std::string& path, const TextLine& l) {
  const Matrix m = parse_matrix<Matrix>(path, l);
  if (!m.isApprox(m.transpose(), 0.0)) {
    throw ReplayInputError(path, l.number, l.fields.front() + " must be symmetric");
  }
  const double smallest = Eigen::SelfAdjointEigenSolver<Matrix>(m).eigenvalues().minCoeff();
  // Round-off of a PSD matrix written in shortest form stays within this of zero.
  if (smallest < -1e-12 * std::max(1.0, m.diagonal().cwiseAbs().maxCoeff())) {
    throw ReplayInputError(path, l.number,
                           l.fields.front() + " must be positive semi-definite (an eigenvalue is " +
                               format_double(smallest) + ")");
  }
  return m;
}

std::uint64_t parse_seed(const std::string& path, const TextLine& l, std::size_t column) {
  const std::string& f = l.fields.at(column);
  std::uint64_t value = 0;
  auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), value);
  if (ec != std::errc() || end != f.data() + f.size()) {
    throw ReplayInputError(
        path, l.number,
        "column " + std::to_string(column + 1) + ": expected an integer >= 0, found " + quoted(f));
  }
  return value;
}

// The number of column `column`, refused unless `ok` holds for it.
template <typename Number, typename Check>
Number checked(const std::string& path, const TextLine& l, std::size_t column, Check ok,
               const char* expected) {
  Number value;
  if constexpr (std::is_same_v<Number, int>) {
    value = parse_int(path, l, column);
  } else {
    value = parse_double(path, l, column);
  }
  if (!ok(value)) {
    throw ReplayInputError(path, l.number,
                           l.fields.front() + ": column " + std::to_string(column + 1) +
                               ": expected " + expected + ", found " + quoted(l.fields[column]));
  }
  return value;
}

int parse_signature(const std::string& path, const TextLine& l, std::size_t column) {
  return checked<int>(
      path, l, column, [](int s) { return s >= 0; }, "a signature >= 0");
}

AssociationMethod parse_method(const std::string& path, const TextLine& l, std::size_t column) {
  for (AssociationMethod m :
       {AssociationMethod::kKnown, AssociationMethod::kNearest, AssociationMethod::kJcbb}) {
    if (l.fields.at(column) == association_method_name(m)) return m;
  }
  throw ReplayInputError(path, l.number,
                         l.fields.front() +
                             ": expected an association method (known, nearest or jcbb), found " +
                             quoted(l.fields[column]));
}

const std::string& parse_estimator(const std::string& path, const TextLine& l, std::size_t column) {
  const std::vector<std::string> names = estimator_names();
  if (std::find(names.begin(), names.end(), l.fields.at(column)) == names.end()) {
    throw ReplayInputError(
        path, l.number,
        l.fields.front() + ": expected an estimator name, found " + quoted(l.fields[column]));
  }
  return l.fields[column];
}

// A name is one field of its line: a space is written %20 and a '%' %25 (the only escapes;
// any other '%' stands for itself), so every name a scenario accepts round-trips.
std::string escaped_name(const std::string& name) {
  std::string out;
  for (const char c : name) {
    if (c == ' ') {
      out += "%20";
    } else if (c == '%') {
      out += "%25";
    } else {
      out += c;
    }
  }
  return out;
}

std::string unescaped_name(const std::string& field) {
  std::string out;
  for (std::size_t i = 0; i < field.size(); ++i) {
    if (field[i] == '%' && field.compare(i, 3, "%20") == 0) {
      out += ' ';
      i += 2;
    } else if (field[i] == '%' && field.compare(i, 3, "%25") == 0) {
      out += '%';
      i += 2;
    } else {
      out += field[i];
    }
  }
  return out;
}

// The same rule as the scenario's name: it names the output folder, so one path component.
std::string read_name(const std::string& path, const TextLine& l) {
  if (l.fields.size() != 2) {
    throw ReplayInputError(path, l.number,
                           "name: expected the name as one field (a space written as %20), "
                           "found " +
                               std::to_string(l.fields.size() - 1) + " fields");
  }
  const std::string name = unescaped_name(l.fields[1]);
  if (const auto problem = input_checks::path_component_problem(name)) {
    throw ReplayInputError(path, l.number,
                           std::string("name: expected ") + input_checks::kPathComponentRule +
                               ", found " + quoted(name) + " (" + *problem + ")");
  }
  return name;
}

// Refuses the first setting of the line the settings' own rule (first_invalid, which the
// scenario reader applies too) refuses: "unscented kappa: expected ..., found -3".
template <typename Params>
void check_settings(const std::string& path, const TextLine& l, const Params& params,
                    const std::vector<std::string>& keys) {
  if (const auto invalid = params.first_invalid()) {
    const auto column = static_cast<std::size_t>(std::find(keys.begin(), keys.end(), invalid->key) -
                                                 keys.begin() + 1);
    throw ReplayInputError(path, l.number,
                           l.fields.front() + " " + invalid->key + ": expected " +
                               invalid->expected + ", found " + l.fields.at(column));
  }
}

// Sizes the input decides, checked against the shared limits before any work.
void check_count(const std::string& path, std::size_t count, std::size_t limit, const char* what) {
  if (count > limit) {
    throw ReplayInputError(path, 0,
                           std::string("expected at most ") + std::to_string(limit) + " " + what +
                               ", found " + std::to_string(count));
  }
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
  const int version = parse_int(path, lines.front(), 1);
  if (version < kOldestVersion || version > kVersion) {
    throw ReplayInputError(path, lines.front().number,
                           "unsupported log version " + std::to_string(version) +
                               " (this program reads versions " + std::to_string(kOldestVersion) +
                               " to " + std::to_string(kVersion) + ")");
  }

  ReplayInput log;
  log.source_path = path;
  log.name = "log";
  NoiseModel noise;
  bool has_noise = false;
  AssociationParams association;
  int association_line = 0;  // the last line that set an association setting
  int dt_line = 0;
  ParticleParams particles;
  std::map<std::string, int> seen_at;  // keys that may appear once: their line
  std::map<int, int> landmark_at;      // landmark id: its line
  auto once = [&](const TextLine& l) {
    const auto [at, fresh] = seen_at.emplace(l.fields.front(), l.number);
    if (!fresh) {
      throw ReplayInputError(path, l.number,
                             quoted(l.fields.front()) + " given twice (first at line " +
                                 std::to_string(at->second) + ")");
    }
  };
  // The association settings, each given once; checked together at the end.
  auto association_setting = [&](const TextLine& l, std::size_t columns) {
    once(l);
    expect_columns(path, l, columns);
    association_line = l.number;
  };
  auto positive = [](double v) { return v > 0.0; };
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const TextLine& l = lines[i];
    const std::string& key = l.fields.front();
    if (key == "u") {
      expect_columns(path, l, 4);
      log.controls.push_back(
          {parse_double(path, l, 1), Control{parse_double(path, l, 2), parse_double(path, l, 3)}});
    } else if (key == "z") {
      if (l.fields.size() < 5 || l.fields.size() > 7) expect_columns(path, l, 5);
      SightingEvent e;
      e.t_s = parse_double(path, l, 1);
      e.z.landmark_id = parse_int(path, l, 2);
      e.z.range_m = parse_distance(path, l, 3);
      e.z.bearing_rad = parse_double(path, l, 4);
      if (l.fields.size() > 5) e.z.signature = parse_signature(path, l, 5);
      if (l.fields.size() > 6) {
        e.truth = l.fields[6] == kClutter ? SightingTruth{true, -1}
                                          : SightingTruth{false, parse_int(path, l, 6)};
      }
      log.sightings.push_back(e);
    } else if (key == "x") {
      expect_columns(path, l, 5);
      log.truth.push_back(
          {parse_double(path, l, 1),
           Pose2(parse_double(path, l, 2), parse_double(path, l, 3), parse_double(path, l, 4))});
    } else if (key == "landmark") {
      if (l.fields.size() != 5) expect_columns(path, l, 4);
      Landmark m;
      m.id = parse_int(path, l, 1);
      m.x_m = parse_coordinate(path, l, 2);
      m.y_m = parse_coordinate(path, l, 3);
      if (l.fields.size() > 4) m.signature = parse_signature(path, l, 4);
      const auto [at, fresh] = landmark_at.emplace(m.id, l.number);
      if (!fresh) {
        throw ReplayInputError(path, l.number,
                               "landmark " + std::to_string(m.id) + " given twice (first at line " +
                                   std::to_string(at->second) + ")");
      }
      log.landmarks.push_back(m);
    } else if (key == "waypoint") {
      expect_columns(path, l, 3);
      log.waypoints_m.emplace_back(parse_coordinate(path, l, 1), parse_coordinate(path, l, 2));
    } else if (key == "end") {
      once(l);
      expect_columns(path, l, 2);
      log.end_s = parse_double(path, l, 1);
    } else if (key == "name") {
      once(l);
      log.name = read_name(path, l);
    } else if (key == "seed") {
      once(l);
      expect_columns(path, l, 2);
      log.seed = parse_seed(path, l, 1);
    } else if (key == "mode") {
      once(l);
      expect_columns(path, l, 2);
      if (l.fields[1] == "slam") {
        log.problem = Problem::kSlam;
      } else if (l.fields[1] == "localization") {
        log.problem = Problem::kLocalization;
      } else {
        throw ReplayInputError(path, l.number, "mode must be 'localization' or 'slam'");
      }
    } else if (key == "filters") {
      once(l);
      if (l.fields.size() < 2) expect_columns(path, l, 2);
      for (std::size_t c = 1; c < l.fields.size(); ++c) {
        const std::string& name = parse_estimator(path, l, c);
        if (std::find(log.filters.begin(), log.filters.end(), name) != log.filters.end()) {
          throw ReplayInputError(path, l.number, "filters: " + quoted(name) + " listed twice");
        }
        log.filters.push_back(name);
      }
    } else if (key == "sensor_range") {
      once(l);
      expect_columns(path, l, 2);
      log.sensor_max_range_m = checked<double>(
          path, l, 1, [](double r) { return r > 0.0 && input_checks::coordinate_in_range(r); },
          "a range from 0 to 1e6 (m), not 0");
    } else if (key == "dt") {
      once(l);
      expect_columns(path, l, 2);
      log.dt_s = checked<double>(path, l, 1, positive, "a time step > 0 (s)");
      dt_line = l.number;
    } else if (key == "initial_pose") {
      once(l);
      log.initial_pose = parse_matrix<Eigen::Vector3d>(path, l);
    } else if (key == "initial_cov") {
      once(l);
      log.initial_cov = parse_covariance<Eigen::Matrix3d>(path, l);
    } else if (key == "control_cov") {
      once(l);
      noise.control_cov = parse_covariance<Eigen::Matrix2d>(path, l);
      has_noise = true;
    } else if (key == "process_cov") {
      once(l);
      noise.process_cov = parse_covariance<Eigen::Matrix3d>(path, l);
      has_noise = true;
    } else if (key == "sensor_cov") {
      once(l);
      noise.sensor_cov = parse_covariance<Eigen::Matrix2d>(path, l);
      has_noise = true;
    } else if (key == "unscented") {
      once(l);
      const Eigen::Vector3d p = parse_matrix<Eigen::Vector3d>(path, l);
      const UnscentedParams u{p(0), p(1), p(2)};
      check_settings(path, l, u, {"alpha", "beta", "kappa"});
      log.unscented = u;
    } else if (key == "innovation_gate") {
      once(l);
      expect_columns(path, l, 3);
      const InnovationGateParams gate{parse_double(path, l, 1), parse_int(path, l, 2)};
      std::string why;
      if (!gate.is_valid(&why)) throw ReplayInputError(path, l.number, why);
      log.innovation_gate = gate;
    } else if (key == "particles") {
      once(l);
      expect_columns(path, l, 3);
      particles.count = checked<int>(
          path, l, 1, [](int n) { return n <= input_checks::kMaxParticles; },
          ("at most " + std::to_string(input_checks::kMaxParticles) + " particles").c_str());
      particles.resample_threshold = parse_double(path, l, 2);
      check_settings(path, l, particles, {"count", "resample_threshold"});
      log.particles = particles;
    } else if (key == "confirm") {
      once(l);
      expect_columns(path, l, 3);
      ProvisionalParams provisional;
      provisional.confirm_sightings = parse_int(path, l, 1);
      provisional.confirm_window_s = parse_double(path, l, 2);
      std::string why;
      if (!provisional.is_valid(&why)) throw ReplayInputError(path, l.number, why);
      log.provisional = provisional;
    } else if (key == "association") {
      association_setting(l, 2);
      association.method = parse_method(path, l, 1);
    } else if (key == "association_for") {
      expect_columns(path, l, 3);
      const std::string& name = parse_estimator(path, l, 1);
      for (const auto& [other, method] : log.association_by_estimator) {
        if (other == name) {
          throw ReplayInputError(path, l.number, "association_for " + name + " given twice");
        }
      }
      log.association_by_estimator.emplace_back(name, parse_method(path, l, 2));
    } else if (key == "association_gates") {
      association_setting(l, 3);
      association.pairing_gate_probability = parse_double(path, l, 1);
      association.new_landmark_probability = parse_double(path, l, 2);
    } else if (key == "use_signature") {
      association_setting(l, 2);
      association.use_signature =
          checked<int>(
              path, l, 1, [](int v) { return v == 0 || v == 1; }, "0 or 1") == 1;
    } else if (key == "association_ranges") {
      association_setting(l, 3);
      association.candidate_range_m = parse_double(path, l, 1);
      association.sensor_range_m = parse_double(path, l, 2);
    } else if (key == "jcbb_max_nodes") {
      association_setting(l, 2);
      association.jcbb_max_nodes = parse_int(path, l, 1);
    } else if (key == "prune_misses") {
      association_setting(l, 2);
      association.prune_misses = parse_int(path, l, 1);
    } else if (key == "motion") {
      // motion car L H A B: the car model's geometry (no line: the unicycle).
      expect_columns(path, l, 6);
      if (l.fields[1] != "car") {
        throw ReplayInputError(path, l.number,
                               "column 2: expected car, found " + quoted(l.fields[1]));
      }
      CarGeometry g;
      g.wheelbase_m = parse_double(path, l, 2);
      g.encoder_offset_m = parse_double(path, l, 3);
      g.laser_forward_m = parse_double(path, l, 4);
      g.laser_left_m = parse_double(path, l, 5);
      if (const auto why = car_geometry_problem(g)) throw ReplayInputError(path, l.number, *why);
      log.motion = std::make_shared<CarModel>(g);
    } else {
      throw ReplayInputError(path, l.number, "unknown keyword " + quoted(key));
    }
  }
  // The writer ends every log with `end`: without it the file was cut short.
  if (!log.end_s) {
    throw ReplayInputError(path, 0,
                           "truncated after line " + std::to_string(lines.back().number) +
                               ": no 'end' record (every log ends with 'end T')");
  }
  if (log.controls.empty()) throw ReplayInputError(path, 0, "no control events ('u' lines)");
  check_count(path, log.controls.size(), input_checks::kMaxSteps, "commands ('u' lines)");
  check_count(path, log.truth.size(), input_checks::kMaxSteps, "true poses ('x' lines)");
  check_count(path, log.landmarks.size(), input_checks::kMaxLandmarks, "landmarks");
  check_count(path, log.waypoints_m.size(), input_checks::kMaxWaypoints, "waypoints");
  if (association_line > 0) {
    std::string why;
    if (!association.is_valid(&why)) throw ReplayInputError(path, association_line, why);
    log.association = association;
  } else if (!log.association_by_estimator.empty()) {
    log.association = association;
  }
  if (has_noise) log.noise = noise;
  // Events may come in any order; equal times keep the order of the file.
  stable_sort_by_time(&log.controls);
  stable_sort_by_time(&log.sightings);
  stable_sort_by_time(&log.truth);
  // The scenario's rule for dt: the span it divides is at most kMaxSteps steps of it (a dt
  // of 1e-300 would call a run of a minute 10^301 steps in the report).
  if (log.dt_s) {
    const double first_s = log.controls.front().t_s;
    const double span_s = std::max(log.end_s.value_or(first_s) - first_s, *log.dt_s);
    if (!input_checks::step_count(span_s, *log.dt_s)) {
      throw ReplayInputError(path, dt_line,
                             "dt: expected at most " + std::to_string(input_checks::kMaxSteps) +
                                 " steps of it from the first command to the end, found " +
                                 format_significant(span_s / *log.dt_s, 3));
    }
  }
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
      "z T ID RANGE BEARING [SIGNATURE [SOURCE]] = sighting at T; x T X Y THETA = true pose "
      "at T\n";
  if (!log.name.empty()) out += "name " + escaped_name(log.name) + "\n";
  if (log.seed) out += "seed " + std::to_string(*log.seed) + "\n";
  if (log.problem) out += std::string("mode ") + problem_name(*log.problem) + "\n";
  if (!log.filters.empty()) {
    out += "filters";
    for (const std::string& f : log.filters) out += " " + f;
    out += "\n";
  }
  if (log.sensor_max_range_m) out += "sensor_range " + num(*log.sensor_max_range_m) + "\n";
  if (log.dt_s) out += "dt " + num(*log.dt_s) + "\n";
  if (const auto* car = dynamic_cast<const CarModel*>(log.motion.get())) {
    const CarGeometry& g = car->geometry();
    out += "motion car " + num(g.wheelbase_m) + " " + num(g.encoder_offset_m) + " " +
           num(g.laser_forward_m) + " " + num(g.laser_left_m) + "\n";
  }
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
  if (log.innovation_gate) {
    out += "innovation_gate " + num(log.innovation_gate->probability) + " " +
           std::to_string(log.innovation_gate->reopen_after) + "\n";
  }
  if (log.association) {
    const AssociationParams& a = *log.association;
    out += std::string("association ") + association_method_name(a.method) + "\n";
    out += "association_gates " + num(a.pairing_gate_probability) + " " +
           num(a.new_landmark_probability) + "\n";
    out += std::string("use_signature ") + (a.use_signature ? "1" : "0") + "\n";
    out += "association_ranges " + num(a.candidate_range_m) + " " + num(a.sensor_range_m) + "\n";
    out += "jcbb_max_nodes " + std::to_string(a.jcbb_max_nodes) + "\n";
    out += "prune_misses " + std::to_string(a.prune_misses) + "\n";
  }
  for (const auto& [name, method] : log.association_by_estimator) {
    out += "association_for " + name + " " + association_method_name(method) + "\n";
  }
  if (log.particles) {
    out += "particles " + std::to_string(log.particles->count) + " " +
           num(log.particles->resample_threshold) + "\n";
  }
  // Written only when the list is on, so the logs of other runs stay as they were.
  if (log.provisional && log.provisional->enabled()) {
    out += "confirm " + std::to_string(log.provisional->confirm_sightings) + " " +
           num(log.provisional->confirm_window_s) + "\n";
  }
  for (const Landmark& l : log.landmarks) {
    out += "landmark " + std::to_string(l.id) + " " + num(l.x_m) + " " + num(l.y_m) + " " +
           std::to_string(l.signature) + "\n";
  }
  for (const Eigen::Vector2d& w : log.waypoints_m) {
    out += "waypoint " + num(w.x()) + " " + num(w.y()) + "\n";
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
             " " + num(e.z.bearing_rad) + " " + std::to_string(e.z.signature);
      if (e.truth) {
        out +=
            " " + (e.truth->clutter ? std::string(kClutter) : std::to_string(e.truth->landmark_id));
      }
      out += "\n";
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
  log.motion = setup.motion;
  log.unscented = setup.unscented;
  log.innovation_gate = setup.innovation_gate;
  log.association = setup.association;
  log.particles = setup.particles;
  log.provisional = setup.provisional;
  log.sensor_max_range_m = record.sensor_max_range_m;
  log.dt_s = record.dt_s;
  log.waypoints_m = record.waypoints_m;
  for (const FilterTrack& track : record.filters) {
    log.filters.push_back(track.name);
    for (AssociationMethod m :
         {AssociationMethod::kKnown, AssociationMethod::kNearest, AssociationMethod::kJcbb}) {
      if (track.association_method == association_method_name(m) && m != setup.association.method)
        log.association_by_estimator.emplace_back(track.name, m);
    }
  }
  log.landmarks = record.true_landmarks;
  if (log.landmarks.empty()) log.landmarks = setup.known_map;
  const std::size_t n = record.t_s.size();
  const bool scan_truth = record.scan_truth.size() == n;
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) log.controls.push_back({record.t_s[k - 1], record.command[k]});
    for (std::size_t j = 0; j < record.scan[k].size(); ++j) {
      SightingEvent e{record.t_s[k], record.scan[k][j], std::nullopt};
      if (scan_truth && j < record.scan_truth[k].size()) e.truth = record.scan_truth[k][j];
      log.sightings.push_back(e);
    }
    if (record.has_truth) log.truth.push_back({record.t_s[k], record.true_pose[k]});
  }
  if (n > 0) log.end_s = record.t_s.back();
  return log;
}

}  // namespace slamlab
