#include "results/record_io.hpp"
#include "core/estimator_registry.hpp"
#include "io/input_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace slamlab {

using Json = nlohmann::json;

namespace {

// 2: a filter's per-step numbers (mean, pose covariance, NIS) as base64 of little-endian
// float64 instead of JSON numbers, a third of the bytes and one string to parse instead of
// a number per value. 1 (numbers as JSON) is still read.
constexpr int kFormatVersion = 2;
constexpr int kOldestFormatVersion = 1;

Json pose_json(const Pose2& p) { return Json::array({p(0), p(1), p(2)}); }

Json matrix_json(const Eigen::MatrixXd& m) {
  Json rows = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

Json scan_json(const Scan& scan) {
  Json out = Json::array();
  for (const Sighting& o : scan) {
    out.push_back(Json::array({o.landmark_id, o.range_m, o.bearing_rad, o.signature}));
  }
  return out;
}

constexpr char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

// Doubles a packed string holds at most: 786,432 bytes, exactly 1 MiB of base64 (no padding),
// the readers' limit of a string.
constexpr std::size_t kDoublesPerChunk = 3 * (1 << 15);

// Doubles to a JSON list of base64 strings (RFC 4648, padded) of their little-endian IEEE-754
// bytes, kDoublesPerChunk to a string, written as they come: the bits exactly, whatever the
// host's byte order, in bounded memory. No doubles: an empty list.
class Base64Doubles {
 public:
  explicit Base64Doubles(std::ostream& out) : out_(out) { out_ << '['; }
  void add(double x) {
    if (in_chunk_ == kDoublesPerChunk) end_chunk();
    if (in_chunk_ == 0) out_ << (chunks_++ > 0 ? ",\"" : "\"");
    ++in_chunk_;
    std::uint64_t bits = 0;
    std::memcpy(&bits, &x, sizeof bits);
    for (int b = 0; b < 8; ++b) {
      group_[filled_++] = static_cast<unsigned char>(bits >> (8 * b));
      if (filled_ == 3) flush_group();
    }
  }
  void finish() {
    if (in_chunk_ > 0) end_chunk();
    out_ << ']';
  }

 private:
  void end_chunk() {
    pad();
    out_ << '"';
    in_chunk_ = 0;
  }
  void pad() {
    if (filled_ == 0) return;
    const std::size_t n = filled_;
    for (std::size_t i = n; i < 3; ++i) group_[i] = 0;
    char chars[4];
    encode(chars);
    for (std::size_t i = n + 1; i < 4; ++i) chars[i] = '=';
    out_.write(chars, 4);
    filled_ = 0;
  }
  void encode(char* chars) const {
    const unsigned v = (unsigned{group_[0]} << 16) | (unsigned{group_[1]} << 8) | group_[2];
    for (int i = 0; i < 4; ++i) chars[i] = kBase64[(v >> (18 - 6 * i)) & 63u];
  }
  void flush_group() {
    char chars[4];
    encode(chars);
    out_.write(chars, 4);
    filled_ = 0;
  }
  std::ostream& out_;
  unsigned char group_[3] = {0, 0, 0};
  std::size_t filled_ = 0;
  std::size_t in_chunk_ = 0;  // doubles in the string being written
  std::size_t chunks_ = 0;
};

// The doubles base64 text holds, or the reason it holds none: characters outside the
// alphabet, padding not at the end, or a length that is not whole doubles.
std::optional<std::vector<double>> doubles_from_base64(const std::string& text, std::string* why) {
  int value_of[256];
  std::fill(std::begin(value_of), std::end(value_of), -1);
  for (int i = 0; i < 64; ++i) value_of[static_cast<unsigned char>(kBase64[i])] = i;
  if (text.size() % 4 != 0) {
    *why = "a length that is a multiple of 4, found " + std::to_string(text.size()) + " characters";
    return std::nullopt;
  }
  std::vector<unsigned char> bytes;
  bytes.reserve(text.size() / 4 * 3);
  // Padding: one or two '=' ending the last group only.
  std::size_t pad = 0;
  while (pad < 2 && pad < text.size() && text[text.size() - 1 - pad] == '=') ++pad;
  for (std::size_t i = 0; i < text.size(); i += 4) {
    const std::size_t chars = i + 4 == text.size() ? 4 - pad : 4;
    unsigned v = 0;
    for (std::size_t c = 0; c < 4; ++c) {
      const unsigned char ch = static_cast<unsigned char>(text[i + c]);
      if (c < chars && value_of[ch] < 0) {
        *why = "base64 characters, found " +
               input_checks::quoted(std::string(1, static_cast<char>(ch))) + " at offset " +
               std::to_string(i + c);
        return std::nullopt;
      }
      v = (v << 6) | (c < chars ? static_cast<unsigned>(value_of[ch]) : 0u);
    }
    for (std::size_t b = 0; b + 1 < chars; ++b) {
      bytes.push_back(static_cast<unsigned char>(v >> (16 - 8 * b)));
    }
  }
  if (bytes.size() % 8 != 0) {
    *why = "whole float64 values, found " + std::to_string(bytes.size()) + " bytes";
    return std::nullopt;
  }
  std::vector<double> values(bytes.size() / 8);
  for (std::size_t k = 0; k < values.size(); ++k) {
    std::uint64_t bits = 0;
    for (int b = 0; b < 8; ++b)
      bits |= std::uint64_t{bytes[8 * k + static_cast<std::size_t>(b)]} << (8 * b);
    std::memcpy(&values[k], &bits, sizeof bits);
  }
  return values;
}

bool same_bits(double a, double b) {
  std::uint64_t x = 0, y = 0;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}

// Every covariance equal to its transpose bit for bit: then only the upper triangle is kept.
bool all_symmetric(const std::vector<Eigen::Matrix3d>& covariances) {
  for (const Eigen::Matrix3d& P : covariances) {
    for (int r = 0; r < 3; ++r)
      for (int c = r + 1; c < 3; ++c)
        if (!same_bits(P(r, c), P(c, r))) return false;
  }
  return true;
}

// Reading: every access goes through `at` with the path for the message.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw std::invalid_argument(input_checks::printable(file_ + ": " + path + ": " + what));
  }
  // "expected <what>, found <the value>", the value quoted short or named by its type.
  [[noreturn]] void expected(const std::string& path, const std::string& what,
                             const Json& found) const {
    fail(path, "expected " + what + ", found " + describe(found));
  }
  const Json& at(const Json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object() || !j.contains(key)) fail(path + key, "missing");
    return j.at(key);
  }
  double number(const Json& j, const std::string& path) const {
    if (!j.is_number()) expected(path, "a number", j);
    return j.get<double>();
  }
  // A position or distance of the world (landmarks, waypoints, true poses): the scenario's
  // coordinate rule, so that a record holds nothing the scenario reader would refuse.
  double coordinate(const Json& j, const std::string& path) const {
    const double x = number(j, path);
    if (!input_checks::coordinate_in_range(x)) expected(path, input_checks::kCoordinateRule, j);
    return x;
  }
  // A bearing or heading: finite.
  double finite(const Json& j, const std::string& path) const {
    const double x = number(j, path);
    if (!std::isfinite(x)) expected(path, "a finite number", j);
    return x;
  }
  int integer(const Json& j, const std::string& path) const {
    const auto fits = [&j] {
      constexpr auto kMax = std::numeric_limits<int>::max();
      if (j.is_number_unsigned()) return j.get<std::uint64_t>() <= std::uint64_t{kMax};
      const std::int64_t x = j.get<std::int64_t>();
      return x >= std::numeric_limits<int>::min() && x <= kMax;
    };
    if (!j.is_number_integer() || !fits()) expected(path, "an integer of 32 bits", j);
    return j.get<int>();
  }
  std::string string(const Json& j, const std::string& path) const {
    if (!j.is_string()) expected(path, "a string", j);
    return j.get<std::string>();
  }
  const Json& array(const Json& j, const std::string& path, std::size_t size = 0) const {
    if (!j.is_array() || (size && j.size() != size)) {
      expected(path, size ? "a list of " + std::to_string(size) : "a list", j);
    }
    return j;
  }
  // Version 2's packed numbers: a list of base64 strings of float64 values, per_step of them
  // a step; steps > 0: exactly that many steps. Their ranges are the caller's to check.
  std::vector<double> doubles(const Json& j, const std::string& path, std::size_t per_step,
                              std::size_t steps, const std::string& what) const {
    array(j, path);
    std::vector<double> values;
    for (std::size_t c = 0; c < j.size(); ++c) {
      const std::string chunk_path = path + "[" + std::to_string(c) + "]";
      if (!j[c].is_string()) expected(chunk_path, "a base64 string", j[c]);
      std::string why;
      const std::optional<std::vector<double>> chunk =
          doubles_from_base64(j[c].get_ref<const std::string&>(), &why);
      if (!chunk) fail(chunk_path, "expected " + why);
      values.insert(values.end(), chunk->begin(), chunk->end());
    }
    if (values.size() % per_step != 0 || (steps > 0 && values.size() != per_step * steps)) {
      fail(path, "expected " + std::to_string(per_step) + " float64 (" + what + ") per step" +
                     (steps > 0 ? " for " + std::to_string(steps) + " steps" : "") + ", found " +
                     std::to_string(values.size()) + " values");
    }
    return values;
  }
  static std::string describe(const Json& j) {
    switch (j.type()) {
      case Json::value_t::array:
        return "a list of " + std::to_string(j.size());
      case Json::value_t::object:
        return "an object";
      case Json::value_t::null:
        return "null";
      case Json::value_t::string:
        return input_checks::quoted(j.get<std::string>());
      default:
        return input_checks::printable(j.dump(), input_checks::kMaxQuotedChars);
    }
  }
  // An estimate: finite (a diverged filter's track ends before its first non-finite pose).
  Pose2 pose(const Json& j, const std::string& path) const {
    array(j, path, 3);
    return Pose2(finite(j[0], path + "[0]"), finite(j[1], path + "[1]"),
                 finite(j[2], path + "[2]"));
  }
  // A true pose: a position within the world's coordinates.
  Pose2 true_pose(const Json& j, const std::string& path) const {
    array(j, path, 3);
    return Pose2(coordinate(j[0], path + "[0]"), coordinate(j[1], path + "[1]"),
                 finite(j[2], path + "[2]"));
  }
  Eigen::MatrixXd matrix(const Json& j, int n, const std::string& path) const {
    array(j, path, static_cast<std::size_t>(n));
    Eigen::MatrixXd m(n, n);
    for (int r = 0; r < n; ++r) {
      const std::string row_path = path + "[" + std::to_string(r) + "]";
      array(j[r], row_path, static_cast<std::size_t>(n));
      for (int c = 0; c < n; ++c)
        m(r, c) = number(j[r][c], row_path + "[" + std::to_string(c) + "]");
    }
    return m;
  }
  Scan scan(const Json& j, const std::string& path) const {
    Scan out;
    array(j, path);
    for (std::size_t i = 0; i < j.size(); ++i) {
      const std::string p = path + "[" + std::to_string(i) + "]";
      array(j[i], p, 4);
      // Not only >= 0: the simulator's Gaussian range noise makes a sighting of a landmark
      // closer than the noise negative now and then, and the record holds what it saw.
      out.push_back(Sighting{integer(j[i][0], p + "[0]"), coordinate(j[i][1], p + "[1]"),
                             finite(j[i][2], p + "[2]"), integer(j[i][3], p + "[3]")});
    }
    return out;
  }

 private:
  std::string file_;
};

}  // namespace

namespace {

// The writer below emits the bytes nlohmann's dump() of the whole record as one DOM would
// (keys in sorted order, no spaces, the same number forms), but builds one small value at a
// time, so a long run's record is never held twice in memory.
class JsonStream {
 public:
  explicit JsonStream(std::ostream& out) : out_(out) {}
  // A member's value (after key) or, through element, an array's.
  void value(const Json& j) {
    after_key_ = false;
    out_ << j.dump();
  }
  // Object members: call key() before each value, in ascending key order. A container
  // opened as an array element needs no element() call.
  void begin_object() { open('{'); }
  void end_object() { close('}'); }
  void begin_array() { open('['); }
  void end_array() { close(']'); }
  void key(const char* name) {
    comma();
    out_ << Json(name).dump() << ':';
    after_key_ = true;
  }
  void element(const Json& j) {
    comma();
    value(j);
  }
  // A member's value written directly (after key): text that needs no JSON escaping.
  std::ostream& raw_value() {
    after_key_ = false;
    return out_;
  }

 private:
  void comma() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (!first_.empty()) {
      if (!first_.back()) out_ << ',';
      first_.back() = false;
    }
  }
  void open(char c) {
    comma();
    out_ << c;
    first_.push_back(true);
  }
  void close(char c) {
    first_.pop_back();
    out_ << c;
  }
  std::ostream& out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
};

Json marks_json(const std::vector<LandmarkEstimate>& estimates) {
  Json marks = Json::array();
  for (const LandmarkEstimate& e : estimates) {
    marks.push_back({{"id", e.id},
                     {"mean", Json::array({e.mean_m.x(), e.mean_m.y()})},
                     {"cov", matrix_json(e.cov_m2)},
                     {"observations", e.observations}});
  }
  return marks;
}

void write_filter(JsonStream& js, const FilterTrack& t) {
  // Members in ascending key order, as the DOM of nlohmann::json sorts them.
  js.begin_object();
  if (std::any_of(t.association.begin(), t.association.end(),
                  [](const auto& scan) { return !scan.empty(); })) {
    // Per step, per sighting [kind (0 matched, 1 new landmark, 2 rejected, 3 tentative), id].
    js.key("association");
    js.begin_array();
    for (const auto& scan : t.association) {
      Json row = Json::array();
      for (const SightingAssociation& a : scan) {
        row.push_back(Json::array({static_cast<int>(a.kind), a.landmark_id}));
      }
      js.element(row);
    }
    js.end_array();
  }
  if (!t.association_method.empty()) {
    js.key("association_method");
    js.value(t.association_method);
  }
  if (t.landmark_ids_are_sighting_ordinals) {  // only where it is so
    js.key("landmark_ids_are_sighting_ordinals");
    js.value(true);
  }
  js.key("diverged_step");
  js.value(t.diverged_step);
  js.key("first_seen_step");
  js.value(t.first_seen_step);
  if (t.jcbb_budget_exhausted_steps > 0) {  // only where the search ran out
    js.key("jcbb_budget_exhausted_steps");
    js.value(t.jcbb_budget_exhausted_steps);
  }
  // Per step: x, y, theta.
  const auto base64 = [&js](const char* key, auto&& add_values) {
    js.key(key);
    Base64Doubles encoder(js.raw_value());
    add_values(encoder);
    encoder.finish();
  };
  base64("mean_b64", [&t](Base64Doubles& e) {
    for (const Pose2& m : t.mean)
      for (int i = 0; i < 3; ++i) e.add(m(i));
  });
  js.key("name");
  js.value(t.name);
  if (!t.nis.empty()) {  // estimators with an innovation; NaN where a step corrected nothing
    base64("nis_b64", [&t](Base64Doubles& e) {
      for (const double x : t.nis) e.add(x);
    });
    js.key("nis_dof");
    js.begin_array();
    for (const int d : t.nis_dof) js.element(d);
    js.end_array();
  }
  // Per step the upper triangle row by row (xx, xy, xtheta, yy, ytheta, thetatheta) when every
  // matrix is symmetric bit for bit, else all nine entries row by row.
  const bool symmetric = all_symmetric(t.pose_cov);
  base64("pose_cov_b64", [&t, symmetric](Base64Doubles& e) {
    for (const Eigen::Matrix3d& P : t.pose_cov)
      for (int r = 0; r < 3; ++r)
        for (int c = symmetric ? r : 0; c < 3; ++c) e.add(P(r, c));
  });
  js.key("pose_cov_symmetric");
  js.value(symmetric);
  js.key("reason");
  js.value(t.reason);
  if (!t.removed_landmarks.empty()) {
    js.key("removed_landmarks");
    js.value(t.removed_landmarks);
  }
  js.key("runtime_us_per_step");
  js.value(t.runtime_us_per_step);
  if (!t.samples.empty()) {
    // Particles: [x, y, theta, weight] rows per recorded step.
    js.key("samples");
    js.begin_array();
    for (const SampleSnapshot& s : t.samples) {
      Json poses = Json::array();
      for (const PoseSample& p : s.samples) {
        poses.push_back(Json::array({p.pose(0), p.pose(1), p.pose(2), p.weight}));
      }
      js.element({{"step", s.step}, {"particles", poses}});
    }
    js.end_array();
  }
  js.key("snapshots");
  js.begin_array();
  for (const LandmarkSnapshot& s : t.snapshots) {
    Json snapshot = {{"step", s.step}, {"landmarks", marks_json(s.landmarks)}};
    // Tentative landmarks (sensor.confirm_sightings): only where there are some.
    if (!s.provisional.empty()) snapshot["provisional"] = marks_json(s.provisional);
    js.element(snapshot);
  }
  js.end_array();
  js.key("status");
  js.value(track_status_name(t.status));
  js.end_object();
}

}  // namespace

void write_record_json(std::ostream& out, const RunRecord& r) {
  JsonStream js(out);
  // Members in ascending key order, as the DOM of nlohmann::json sorts them.
  js.begin_object();
  js.key("command_line");
  js.value(r.command_line);
  js.key("description");
  js.value(r.description);
  js.key("dt_s");
  js.value(r.dt_s);
  js.key("filters");
  js.begin_array();
  for (const FilterTrack& t : r.filters) write_filter(js, t);
  js.end_array();
  js.key("format");
  js.value("slamlab run record");
  js.key("has_truth");
  js.value(r.has_truth);
  js.key("mode");
  js.value(problem_name(r.problem));
  js.key("parameters");
  Json parameters = Json::array();
  for (const auto& [label, value] : r.parameters) parameters.push_back(Json::array({label, value}));
  js.value(parameters);
  js.key("scenario_name");
  js.value(r.scenario_name);
  js.key("seed");
  js.value(r.seed);
  js.key("sensor_max_range_m");
  js.value(r.sensor_max_range_m);
  js.key("snapshot_every");
  js.value(r.snapshot_every);
  js.key("steps");
  js.begin_array();
  for (int k = 0; k < r.step_count(); ++k) {
    Json step = {{"t", r.t_s[k]},
                 {"true_pose", pose_json(r.true_pose[k])},
                 {"command", Json::array({r.command[k].v_mps, r.command[k].omega_radps})},
                 {"scan", scan_json(r.scan[k])}};
    if (static_cast<std::size_t>(k) < r.scan_truth.size()) {
      // Per sighting [clutter (0 or 1), true landmark id].
      Json truth = Json::array();
      for (const SightingTruth& t : r.scan_truth[static_cast<std::size_t>(k)]) {
        truth.push_back(Json::array({t.clutter ? 1 : 0, t.landmark_id}));
      }
      step["truth"] = truth;
    }
    js.element(step);
  }
  js.end_array();
  if (!r.title.empty()) {
    js.key("title");
    js.value(r.title);
  }
  js.key("true_landmarks");
  Json landmarks = Json::array();
  for (const Landmark& l : r.true_landmarks) {
    landmarks.push_back(Json::array({l.id, l.x_m, l.y_m, l.signature}));
  }
  js.value(landmarks);
  js.key("version");
  js.value(kFormatVersion);
  js.key("waypoints_m");
  Json waypoints = Json::array();
  for (const Eigen::Vector2d& w : r.waypoints_m) waypoints.push_back(Json::array({w.x(), w.y()}));
  js.value(waypoints);
  js.end_object();
  out << '\n';
}

std::string record_to_json(const RunRecord& r) {
  std::ostringstream out;
  write_record_json(out, r);
  return out.str();
}

namespace {

std::string num_text(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return Json(x).dump();
}

// Version 2's mean_b64, pose_cov_b64 and pose_cov_symmetric of a filter: the same values
// and the same rules as version 1's mean and pose_cov lists.
void read_packed_track(const Json& fj, const std::string& p, std::size_t steps, const Reader& in,
                       FilterTrack* t) {
  const std::vector<double> mean =
      in.doubles(in.at(fj, "mean_b64", p), p + "mean_b64", 3, 0, "pose (x, y, theta)");
  const std::size_t n = mean.size() / 3;
  if (n > steps) in.fail(p + "mean_b64", "longer than the steps");
  const Json& symmetric_json = in.at(fj, "pose_cov_symmetric", p);
  if (!symmetric_json.is_boolean()) {
    in.expected(p + "pose_cov_symmetric", "true or false", symmetric_json);
  }
  const bool symmetric = symmetric_json.get<bool>();
  const std::size_t per_step = symmetric ? 6 : 9;
  const std::vector<double> cov =
      in.doubles(in.at(fj, "pose_cov_b64", p), p + "pose_cov_b64", per_step, n,
                 symmetric ? "covariance upper triangle" : "covariance");
  if (cov.size() != per_step * n) {
    in.fail(p + "pose_cov_b64", "expected " + std::to_string(per_step) + " float64 per step for " +
                                    std::to_string(n) + " steps, found " +
                                    std::to_string(cov.size()) + " values");
  }
  t->mean.reserve(n);
  t->pose_cov.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Pose2 pose(mean[3 * k], mean[3 * k + 1], mean[3 * k + 2]);
    if (!pose.allFinite()) {
      in.fail(p + "mean_b64", "expected finite numbers at step " + std::to_string(k) + ", found " +
                                  num_text(pose(0)) + ", " + num_text(pose(1)) + ", " +
                                  num_text(pose(2)));
    }
    Eigen::Matrix3d P;
    const double* c = &cov[per_step * k];
    for (int r = 0, i = 0; r < 3; ++r) {
      for (int col = symmetric ? r : 0; col < 3; ++col, ++i) {
        if (!std::isfinite(c[i])) {
          in.fail(p + "pose_cov_b64", "expected finite numbers at step " + std::to_string(k) +
                                          ", found " + num_text(c[i]));
        }
        P(r, col) = c[i];
        if (symmetric) P(col, r) = c[i];
      }
    }
    t->mean.push_back(pose);
    t->pose_cov.push_back(P);
  }
}

RunRecord read_record(const std::string& text, const Reader& in) {
  // Before the parser, which recurses once per level.
  if (const auto problem = input_checks::check_json_text(text)) {
    const auto [line, column] = input_checks::line_column(text, problem->offset);
    in.fail(problem->path.empty() ? "(top level)" : problem->path,
            "expected " + problem->expected + ", found " + problem->found + " at line " +
                std::to_string(line) + ", column " + std::to_string(column));
  }
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception& e) {
    in.fail("(file)", std::string("not valid JSON: ") + e.what());
  }
  const auto format = j.is_object() ? j.find("format") : j.end();
  if (format == j.end() || *format != "slamlab run record") {
    in.fail("format", "not a slamlab run record");
  }
  const int version = in.integer(in.at(j, "version", ""), "version");
  if (version < kOldestFormatVersion || version > kFormatVersion) {
    in.fail("version", "expected " + std::to_string(kOldestFormatVersion) + " to " +
                           std::to_string(kFormatVersion) + ", found " + std::to_string(version));
  }
  RunRecord r;
  r.scenario_name = in.string(in.at(j, "scenario_name", ""), "scenario_name");
  // Empty: a record made without a scenario (the library's own runs); any other name must be
  // one that could name its folder.
  const std::optional<std::string> name_problem =
      r.scenario_name.empty() ? std::nullopt
                              : input_checks::path_component_problem(r.scenario_name);
  if (name_problem) {
    in.fail("scenario_name", std::string("expected ") + input_checks::kPathComponentRule +
                                 ", found " + *name_problem);
  }
  if (j.contains("title")) r.title = in.string(j.at("title"), "title");
  r.description = in.string(in.at(j, "description", ""), "description");
  const std::optional<Problem> problem = problem_from_name(in.string(in.at(j, "mode", ""), "mode"));
  if (!problem) in.fail("mode", "expected \"localization\" or \"slam\"");
  r.problem = *problem;
  const Json& seed = in.at(j, "seed", "");
  if (!seed.is_number_unsigned()) in.expected("seed", "an integer >= 0", seed);
  r.seed = seed.get<std::uint64_t>();
  r.dt_s = in.finite(in.at(j, "dt_s", ""), "dt_s");
  if (r.dt_s < 0.0) in.expected("dt_s", "a time step >= 0 (s)", j.at("dt_s"));
  r.sensor_max_range_m = in.coordinate(in.at(j, "sensor_max_range_m", ""), "sensor_max_range_m");
  r.command_line = in.string(in.at(j, "command_line", ""), "command_line");
  const Json& parameters = in.array(in.at(j, "parameters", ""), "parameters");
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const std::string p = "parameters[" + std::to_string(i) + "]";
    in.array(parameters[i], p, 2);
    r.parameters.emplace_back(in.string(parameters[i][0], p + "[0]"),
                              in.string(parameters[i][1], p + "[1]"));
  }
  const Json& landmarks = in.array(in.at(j, "true_landmarks", ""), "true_landmarks");
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const std::string p = "true_landmarks[" + std::to_string(i) + "]";
    in.array(landmarks[i], p, 4);
    r.true_landmarks.push_back(Landmark{
        in.integer(landmarks[i][0], p + "[0]"), in.coordinate(landmarks[i][1], p + "[1]"),
        in.coordinate(landmarks[i][2], p + "[2]"), in.integer(landmarks[i][3], p + "[3]")});
  }
  std::vector<int> landmark_ids;
  for (const Landmark& l : r.true_landmarks) landmark_ids.push_back(l.id);
  if (const auto twice = input_checks::first_duplicate(landmark_ids)) {
    in.fail("true_landmarks[" + std::to_string(twice->second) + "][0]",
            "expected each landmark id once, found " + std::to_string(landmark_ids[twice->second]) +
                " again (already true_landmarks[" + std::to_string(twice->first) + "])");
  }
  const Json& waypoints = in.array(in.at(j, "waypoints_m", ""), "waypoints_m");
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const std::string p = "waypoints_m[" + std::to_string(i) + "]";
    in.array(waypoints[i], p, 2);
    r.waypoints_m.emplace_back(in.coordinate(waypoints[i][0], p + "[0]"),
                               in.coordinate(waypoints[i][1], p + "[1]"));
  }
  const Json& has_truth = in.at(j, "has_truth", "");
  if (!has_truth.is_boolean()) in.fail("has_truth", "expected true or false");
  r.has_truth = has_truth.get<bool>();
  const Json& steps = in.array(in.at(j, "steps", ""), "steps");
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const std::string p = "steps[" + std::to_string(k) + "].";
    const Json& t = in.at(steps[k], "t", p);
    r.t_s.push_back(in.finite(t, p + "t"));
    if (k > 0 && r.t_s[k] < r.t_s[k - 1]) {
      in.expected(p + "t", "a time not before the step's before (" + num_text(r.t_s[k - 1]) + ")",
                  t);
    }
    r.true_pose.push_back(in.true_pose(in.at(steps[k], "true_pose", p), p + "true_pose"));
    const Json& u = in.array(in.at(steps[k], "command", p), p + "command", 2);
    r.command.push_back(
        Control{in.finite(u[0], p + "command[0]"), in.finite(u[1], p + "command[1]")});
    r.scan.push_back(in.scan(in.at(steps[k], "scan", p), p + "scan"));
    if (steps[k].contains("truth")) {  // simulated runs
      const Json& truth = in.array(steps[k].at("truth"), p + "truth");
      if (truth.size() != r.scan.back().size()) in.fail(p + "truth", "expected one per sighting");
      std::vector<SightingTruth> row;
      for (std::size_t i = 0; i < truth.size(); ++i) {
        const std::string tp = p + "truth[" + std::to_string(i) + "]";
        in.array(truth[i], tp, 2);
        row.push_back(SightingTruth{in.integer(truth[i][0], tp + "[0]") != 0,
                                    in.integer(truth[i][1], tp + "[1]")});
      }
      if (r.scan_truth.size() != k) in.fail(p + "truth", "given for some steps only");
      r.scan_truth.push_back(std::move(row));
    }
  }
  const Json& filters = in.array(in.at(j, "filters", ""), "filters");
  if (filters.size() > input_checks::kMaxFilters) {
    in.fail("filters", "expected at most " + std::to_string(input_checks::kMaxFilters) +
                           " filters, found " + std::to_string(filters.size()));
  }
  for (std::size_t f = 0; f < filters.size(); ++f) {
    const std::string p = "filters[" + std::to_string(f) + "].";
    const Json& fj = filters[f];
    FilterTrack t;
    t.name = in.string(in.at(fj, "name", p), p + "name");
    const std::vector<std::string> known = estimator_names();
    if (std::find(known.begin(), known.end(), t.name) == known.end()) {
      in.fail(p + "name",
              "expected the name of an estimator, found " + input_checks::quoted(t.name));
    }
    const std::optional<TrackStatus> status =
        track_status_from_name(in.string(in.at(fj, "status", p), p + "status"));
    if (!status) in.fail(p + "status", "expected \"ok\" or \"diverged\"");
    t.status = *status;
    t.reason = in.string(in.at(fj, "reason", p), p + "reason");
    t.diverged_step = in.integer(in.at(fj, "diverged_step", p), p + "diverged_step");
    t.runtime_us_per_step =
        in.number(in.at(fj, "runtime_us_per_step", p), p + "runtime_us_per_step");
    if (version == 1) {
      const Json& mean = in.array(in.at(fj, "mean", p), p + "mean");
      const Json& cov = in.array(in.at(fj, "pose_cov", p), p + "pose_cov", mean.size());
      if (mean.size() > steps.size()) in.fail(p + "mean", "longer than the steps");
      for (std::size_t k = 0; k < mean.size(); ++k) {
        const std::string i = "[" + std::to_string(k) + "]";
        t.mean.push_back(in.pose(mean[k], p + "mean" + i));
        t.pose_cov.push_back(in.matrix(cov[k], 3, p + "pose_cov" + i));
      }
    } else {
      read_packed_track(fj, p, steps.size(), in, &t);
    }
    const Json& snapshots = in.array(in.at(fj, "snapshots", p), p + "snapshots");
    for (std::size_t s = 0; s < snapshots.size(); ++s) {
      const std::string sp = p + "snapshots[" + std::to_string(s) + "].";
      LandmarkSnapshot snapshot;
      snapshot.step = in.integer(in.at(snapshots[s], "step", sp), sp + "step");
      const auto read_marks = [&](const char* key, std::vector<LandmarkEstimate>* out) {
        const Json& marks = in.array(in.at(snapshots[s], key, sp), sp + key);
        for (std::size_t m = 0; m < marks.size(); ++m) {
          const std::string mp = sp + key + "[" + std::to_string(m) + "].";
          LandmarkEstimate e;
          e.id = in.integer(in.at(marks[m], "id", mp), mp + "id");
          const Json& mm = in.array(in.at(marks[m], "mean", mp), mp + "mean", 2);
          e.mean_m =
              Eigen::Vector2d(in.finite(mm[0], mp + "mean[0]"), in.finite(mm[1], mp + "mean[1]"));
          e.cov_m2 = in.matrix(in.at(marks[m], "cov", mp), 2, mp + "cov");
          e.observations = in.integer(in.at(marks[m], "observations", mp), mp + "observations");
          out->push_back(e);
        }
      };
      read_marks("landmarks", &snapshot.landmarks);
      if (snapshots[s].contains("provisional")) read_marks("provisional", &snapshot.provisional);
      t.snapshots.push_back(std::move(snapshot));
    }
    const Json& first = in.array(in.at(fj, "first_seen_step", p), p + "first_seen_step");
    for (std::size_t i = 0; i < first.size(); ++i) {
      t.first_seen_step.push_back(
          in.integer(first[i], p + "first_seen_step[" + std::to_string(i) + "]"));
    }
    if (fj.contains("association_method")) {
      t.association_method = in.string(fj.at("association_method"), p + "association_method");
    }
    if (fj.contains("landmark_ids_are_sighting_ordinals")) {
      const std::string key = p + "landmark_ids_are_sighting_ordinals";
      const Json& ordinals = fj.at("landmark_ids_are_sighting_ordinals");
      if (!ordinals.is_boolean()) in.expected(key, "true or false", ordinals);
      t.landmark_ids_are_sighting_ordinals = ordinals.get<bool>();
    }
    if (fj.contains("association")) {  // estimators that report it
      const Json& association = in.array(fj.at("association"), p + "association");
      if (association.size() != t.mean.size()) in.fail(p + "association", "expected one per step");
      for (std::size_t k = 0; k < association.size(); ++k) {
        const std::string ap = p + "association[" + std::to_string(k) + "]";
        const Json& row = in.array(association[k], ap);
        std::vector<SightingAssociation> scan;
        for (std::size_t i = 0; i < row.size(); ++i) {
          const std::string ip = ap + "[" + std::to_string(i) + "]";
          in.array(row[i], ip, 2);
          const int kind = in.integer(row[i][0], ip + "[0]");
          if (kind < 0 || kind > 3) in.fail(ip + "[0]", "expected 0, 1, 2 or 3");
          scan.push_back(SightingAssociation{static_cast<SightingAssociation::Kind>(kind),
                                             in.integer(row[i][1], ip + "[1]")});
        }
        t.association.push_back(std::move(scan));
      }
    }
    if (fj.contains("jcbb_budget_exhausted_steps")) {
      const std::string key = p + "jcbb_budget_exhausted_steps";
      t.jcbb_budget_exhausted_steps = in.integer(fj.at("jcbb_budget_exhausted_steps"), key);
      if (t.jcbb_budget_exhausted_steps < 0 ||
          static_cast<std::size_t>(t.jcbb_budget_exhausted_steps) > t.mean.size()) {
        in.fail(key, "expected a count of steps from 0 to the " + std::to_string(t.mean.size()) +
                         " run, found " + std::to_string(t.jcbb_budget_exhausted_steps));
      }
    }
    if (fj.contains("removed_landmarks")) {  // estimators that pruned their map
      const Json& removed = in.array(fj.at("removed_landmarks"), p + "removed_landmarks");
      for (std::size_t i = 0; i < removed.size(); ++i) {
        t.removed_landmarks.push_back(
            in.integer(removed[i], p + "removed_landmarks[" + std::to_string(i) + "]"));
      }
    }
    if (version >= 2 && fj.contains("nis_b64")) {  // estimators with an innovation
      const std::vector<double> nis =
          in.doubles(fj.at("nis_b64"), p + "nis_b64", 1, t.mean.size(), "NIS value");
      const Json& dof = in.array(in.at(fj, "nis_dof", p), p + "nis_dof", t.mean.size());
      if (nis.size() != t.mean.size() || dof.size() != t.mean.size()) {
        in.fail(p + "nis_b64", "expected one per step that ran (" + std::to_string(t.mean.size()) +
                                   "), found " + std::to_string(nis.size()) + " and " +
                                   std::to_string(dof.size()) + " in nis_dof");
      }
      for (std::size_t k = 0; k < nis.size(); ++k) {
        // NaN: the step corrected nothing; never infinite (a JSON number could not be).
        if (std::isinf(nis[k]))
          in.fail(p + "nis_b64", "expected a finite NIS or NaN at step " + std::to_string(k) +
                                     ", found " + num_text(nis[k]));
        t.nis.push_back(nis[k]);
        t.nis_dof.push_back(in.integer(dof[k], p + "nis_dof[" + std::to_string(k) + "]"));
      }
    }
    if (version == 1 && fj.contains("nis")) {  // estimators with an innovation
      const Json& nis = in.array(fj.at("nis"), p + "nis", t.mean.size());
      const Json& dof = in.array(in.at(fj, "nis_dof", p), p + "nis_dof", t.mean.size());
      for (std::size_t k = 0; k < nis.size(); ++k) {
        const std::string i = "[" + std::to_string(k) + "]";
        t.nis.push_back(nis[k].is_null() ? std::numeric_limits<double>::quiet_NaN()
                                         : in.number(nis[k], p + "nis" + i));
        t.nis_dof.push_back(in.integer(dof[k], p + "nis_dof" + i));
      }
    }
    if (fj.contains("samples")) {  // particle filters only
      const Json& samples = in.array(fj.at("samples"), p + "samples");
      for (std::size_t s = 0; s < samples.size(); ++s) {
        const std::string sp = p + "samples[" + std::to_string(s) + "].";
        SampleSnapshot snapshot;
        snapshot.step = in.integer(in.at(samples[s], "step", sp), sp + "step");
        const Json& rows = in.array(in.at(samples[s], "particles", sp), sp + "particles");
        snapshot.samples.reserve(rows.size());
        for (std::size_t i = 0; i < rows.size(); ++i) {
          const std::string rp = sp + "particles[" + std::to_string(i) + "]";
          in.array(rows[i], rp, 4);
          PoseSample sample;
          sample.pose = Pose2(in.number(rows[i][0], rp + "[0]"), in.number(rows[i][1], rp + "[1]"),
                              in.number(rows[i][2], rp + "[2]"));
          sample.weight = in.number(rows[i][3], rp + "[3]");
          snapshot.samples.push_back(sample);
        }
        t.samples.push_back(std::move(snapshot));
      }
    }
    r.filters.push_back(std::move(t));
  }
  std::vector<std::string> names;
  for (const FilterTrack& t : r.filters) names.push_back(t.name);
  if (const auto twice = input_checks::first_duplicate(names)) {
    in.fail("filters[" + std::to_string(twice->second) + "].name",
            "expected each filter once, found " + input_checks::quoted(names[twice->second]) +
                " again (already filters[" + std::to_string(twice->first) + "])");
  }
  r.snapshot_every = in.integer(in.at(j, "snapshot_every", ""), "snapshot_every");
  return r;
}

}  // namespace

RunRecord record_from_json(const std::string& text, const std::string& file_label) {
  const Reader in(file_label);
  try {
    return read_record(text, in);
  } catch (const Json::exception& e) {
    // Every access is checked before; this keeps a missed one a message naming the file.
    in.fail("(file)", std::string("a value of an unexpected type: ") + e.what());
  }
}

}  // namespace slamlab
