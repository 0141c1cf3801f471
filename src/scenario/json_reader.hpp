#pragma once

// The generic part of reading a scenario: JSON paths in messages, one message form for
// every refusal, "did you mean" suggestions for unknown keys, duplicate keys, and the
// position of a syntax error. Knows nothing of the scenario's sections (scenario_sections.hpp).

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scenario/scenario.hpp"

namespace slamlab::scenario_input {

using nlohmann::json;

inline constexpr std::size_t kMaxShown = 60;  // characters of a found value quoted in a message

// text cut to max_chars on a UTF-8 boundary, with "..." when cut.
std::string shorten(std::string text, std::size_t max_chars);
// The value as JSON text; never throws on odd bytes.
std::string dump(const json& value);
// The found part of a message: the value itself when short, its kind otherwise.
std::string describe(const json& value);
// A JSON path: parent.key (the key escaped when it would break the one-line message) and
// parent[i].
std::string join(const std::string& parent, const std::string& key);
std::string index(const std::string& parent, std::size_t i);
// "a", "b" or "c"
std::string quoted_list(const std::vector<std::string>& names);
// Optimal string alignment distance: Levenshtein plus adjacent transpositions.
std::size_t edit_distance(const std::string& a, const std::string& b);

bool positive(double x);
bool non_negative(double x);
bool any_value(double x);
// The member key of object, or nullptr.
const json* find(const json& object, const std::string& key);

// Reads values out of the parsed document; every refusal goes through fail() so that all
// messages have the one form "<file>: <path>: expected <what>, found <what>".
class JsonReader {
 public:
  explicit JsonReader(std::string file_label) : file_(std::move(file_label)) {}

  [[noreturn]] void fail_text(const std::string& path, const std::string& expected,
                              const std::string& found) const {
    throw ScenarioError(file_ + ": " + (path.empty() ? "(top level)" : path) + ": expected " +
                        expected + ", found " + found);
  }
  [[noreturn]] void fail(const std::string& path, const std::string& expected,
                         const json& found) const {
    fail_text(path, expected, describe(found));
  }
  [[noreturn]] void missing(const std::string& path, const std::string& expected) const {
    throw ScenarioError(file_ + ": " + path + ": required key is missing (expected " + expected +
                        ")");
  }

  // The object at path, with every key checked against the known ones.
  void check_object(const json& value, const std::string& path,
                    const std::vector<std::string>& known, const std::string& expected) const;

  double number(const json& value, const std::string& path, const std::string& expected,
                const std::function<bool(double)>& in_range) const {
    if (!value.is_number()) fail(path, expected, value);
    const double x = value.get<double>();
    if (!std::isfinite(x) || !in_range(x)) fail(path, expected, value);
    return x;
  }

  // Integers may be written 3 or 3.0; 3.5, out-of-range and negative values are refused.
  // Integral floats are accepted only up to 2^53, where every integer is still exact.
  std::uint64_t unsigned_integer(const json& value, const std::string& path,
                                 const std::string& expected, std::uint64_t min,
                                 std::uint64_t max) const {
    std::uint64_t result = 0;
    if (value.is_number_unsigned()) {
      result = value.get<std::uint64_t>();
    } else if (value.is_number_integer()) {
      const std::int64_t signed_value = value.get<std::int64_t>();
      if (signed_value < 0) fail(path, expected, value);
      result = static_cast<std::uint64_t>(signed_value);
    } else if (value.is_number_float()) {
      const double x = value.get<double>();
      if (!std::isfinite(x) || x < 0.0 || x > 9007199254740992.0 || std::floor(x) != x) {
        fail(path, expected, value);
      }
      result = static_cast<std::uint64_t>(x);
    } else {
      fail(path, expected, value);
    }
    if (result < min || result > max) fail(path, expected, value);
    return result;
  }

  int integer(const json& value, const std::string& path, const std::string& expected, int min,
              int max) const {
    std::int64_t x = 0;
    if (value.is_number_unsigned()) {
      const std::uint64_t u = value.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(max)) fail(path, expected, value);
      x = static_cast<std::int64_t>(u);
    } else if (value.is_number_integer()) {
      x = value.get<std::int64_t>();
    } else if (value.is_number_float()) {
      const double d = value.get<double>();
      if (!std::isfinite(d) || std::floor(d) != d || d < min || d > max) {
        fail(path, expected, value);
      }
      x = static_cast<std::int64_t>(d);
    } else {
      fail(path, expected, value);
    }
    if (x < min || x > max) fail(path, expected, value);
    return static_cast<int>(x);
  }

  std::string string(const json& value, const std::string& path,
                     const std::string& expected) const {
    if (!value.is_string()) fail(path, expected, value);
    return value.get<std::string>();
  }

  // A fixed-length list of numbers, e.g. [sx, sy, stheta].
  Eigen::VectorXd vector(const json& value, const std::string& path, std::size_t size,
                         const std::string& shape, const std::string& element_expected,
                         const std::function<bool(double)>& in_range) const {
    const std::string expected = shape + " (" + std::to_string(size) + " numbers)";
    if (!value.is_array() || value.size() != size) fail(path, expected, value);
    Eigen::VectorXd out(static_cast<Eigen::Index>(size));
    for (std::size_t i = 0; i < size; ++i) {
      out(static_cast<Eigen::Index>(i)) =
          number(value[i], index(path, i), element_expected, in_range);
    }
    return out;
  }

  // A size x size covariance written as a list of rows: symmetric and positive
  // semi-definite, with round-off allowed relative to its largest entry or eigenvalue.
  Eigen::MatrixXd covariance(const json& value, const std::string& path, int size) const;

 private:
  std::string file_;
};

// The document of json_text; a syntax error, a number out of range or a key given twice in
// one object is thrown as a ScenarioError naming file_label and the position or path.
json parse_document(const std::string& json_text, const JsonReader& reader,
                    const std::string& file_label);

// A covariance given either as standard deviations (<base>_std, diagonal) or as a full
// matrix (<base>_cov) in object at section; giving both is refused because one would
// silently win. nullopt when neither is given.
std::optional<Eigen::MatrixXd> read_std_or_cov(const JsonReader& reader, const json& object,
                                               const std::string& section, const std::string& base,
                                               int size, const std::string& shape);

}  // namespace slamlab::scenario_input
