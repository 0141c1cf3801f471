#include "scenario/json_reader.hpp"

#include "io/input_checks.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

namespace slamlab::scenario_input {
namespace {

// A key as it appears in a path: escaped when it holds characters that would break the
// one-line message.
std::string printable_key(const std::string& key) {
  bool plain = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return static_cast<unsigned char>(c) >= 0x20 && c != '"' && c != '\\' && c != 0x7F;
  });
  return plain ? key : dump(json(key));
}

// nlohmann's what() without its exception id and its own position prefix.
std::string parse_error_reason(const json::exception& error) {
  std::string reason = error.what();
  const std::size_t bracket = reason.find("] ");
  if (reason.rfind("[json.exception.", 0) == 0 && bracket != std::string::npos) {
    reason = reason.substr(bracket + 2);
  }
  const std::string position = "parse error at line ";
  const std::size_t colon = reason.find(": ");
  if (reason.rfind(position, 0) == 0 && colon != std::string::npos) {
    reason = reason.substr(colon + 2);
  }
  const std::string syntax = "syntax error while parsing ";
  if (reason.rfind(syntax, 0) == 0) {
    const std::size_t dash = reason.find(" - ");
    if (dash != std::string::npos) reason = reason.substr(dash + 3);
  }
  return shorten(reason, 120);
}

// Where number (as the parser quotes it) stands in text as a whole token, or text.size().
std::size_t number_offset(const std::string& text, const std::string& number) {
  const auto part_of_token = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' ||
           c == '"';
  };
  for (std::size_t at = text.find(number); at != std::string::npos;
       at = text.find(number, at + 1)) {
    const std::size_t end = at + number.size();
    if ((at == 0 || !part_of_token(text[at - 1])) &&
        (end == text.size() || !part_of_token(text[end]))) {
      return at;
    }
  }
  return text.size();
}

// value as dump() writes it, stopped once more than budget characters are written, so that
// quoting a huge value costs no more than its first characters. Recurses once per level:
// parse_document has refused deep nesting before.
void dump_bounded(const json& value, std::size_t budget, std::string* out) {
  if (value.is_array() || value.is_object()) {
    *out += value.is_array() ? '[' : '{';
    bool first = true;
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (out->size() > budget) return;
      if (!first) *out += ',';
      first = false;
      if (value.is_object()) *out += dump(json(it.key())) + ':';
      dump_bounded(*it, budget, out);
    }
    *out += value.is_array() ? ']' : '}';
  } else {
    *out += dump(value);
  }
}

}  // namespace

std::string shorten(std::string text, std::size_t max_chars) {
  if (text.size() <= max_chars) return text;
  // Cut on a UTF-8 boundary so the message stays valid text.
  std::size_t cut = max_chars;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  text.resize(cut);
  return text + "...";
}

std::string dump(const json& value) {
  // replace: never throw on odd bytes while reporting another error.
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

// The found part of a message: the value itself when short, its kind otherwise.
std::string describe(const json& value) {
  std::string text;
  dump_bounded(value, kMaxShown, &text);
  const bool whole = text.size() <= kMaxShown;
  switch (value.type()) {
    case json::value_t::string:
      return "the string " + shorten(text, kMaxShown);
    case json::value_t::array:
      if (whole) return text;
      return "a list of " + std::to_string(value.size()) + " elements " + shorten(text, kMaxShown);
    case json::value_t::object:
      return (whole ? "the object " : "an object ") + shorten(text, kMaxShown);
    default:
      return text;
  }
}

std::string join(const std::string& parent, const std::string& key) {
  return parent.empty() ? printable_key(key) : parent + "." + printable_key(key);
}

std::string index(const std::string& parent, std::size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += (i + 1 == names.size()) ? " or " : ", ";
    out += "\"" + names[i] + "\"";
  }
  return out;
}

// Optimal string alignment distance: Levenshtein plus adjacent transpositions, so that
// "sped" and "speed" or "alhpa" and "alpha" count as one slip.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

bool positive(double x) { return x > 0.0; }
bool non_negative(double x) { return x >= 0.0; }
bool any_value(double) { return true; }

const json* find(const json& object, const std::string& key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

// The object at path, with every key checked against the known ones.
void JsonReader::check_object(const json& value, const std::string& path,
                              const std::vector<std::string>& known,
                              const std::string& expected) const {
  if (!value.is_object()) fail(path, expected, value);
  for (const auto& item : value.items()) {
    const std::string& key = item.key();
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string best;
    std::size_t best_distance = 3;  // suggest only within edit distance 2
    // An abbreviation ("sig") means its full key more surely than a short key two edits away.
    if (key.size() >= 3) {
      for (const std::string& candidate : known) {
        if (candidate.size() > key.size() && candidate.compare(0, key.size(), key) == 0) {
          best = candidate;
          best_distance = 0;
          break;
        }
      }
    }
    for (const std::string& candidate : known) {
      const std::size_t distance = edit_distance(key, candidate);
      if (distance < best_distance) {
        best_distance = distance;
        best = candidate;
      }
    }
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    std::string found = "unknown key " + shorten(dump(json(key)), kMaxShown);
    if (!best.empty()) found += "; did you mean '" + best + "'?";
    fail_text(join(path, key), "one of the keys " + list, found);
  }
}

// A size x size covariance written as a list of rows: symmetric and positive
// semi-definite, with round-off allowed relative to its largest entry or eigenvalue.
Eigen::MatrixXd JsonReader::covariance(const json& value, const std::string& path, int size) const {
  const std::string n = std::to_string(size);
  const std::string shape =
      "a " + n + "x" + n + " matrix (a list of " + n + " rows of " + n + " numbers)";
  if (!value.is_array() || value.size() != static_cast<std::size_t>(size)) {
    fail(path, shape, value);
  }
  Eigen::MatrixXd m(size, size);
  for (int r = 0; r < size; ++r) {
    const json& row = value[static_cast<std::size_t>(r)];
    const std::string row_path = index(path, static_cast<std::size_t>(r));
    if (!row.is_array() || row.size() != static_cast<std::size_t>(size)) {
      fail(row_path, "a row of " + n + " numbers", row);
    }
    for (int c = 0; c < size; ++c) {
      m(r, c) =
          number(row[static_cast<std::size_t>(c)], index(row_path, static_cast<std::size_t>(c)),
                 "a number", [](double) { return true; });
    }
  }
  const double scale = m.cwiseAbs().maxCoeff();
  for (int r = 0; r < size; ++r) {
    for (int c = r + 1; c < size; ++c) {
      if (std::abs(m(r, c) - m(c, r)) > 1e-12 * scale) {
        const std::string upper =
            index(index(path, static_cast<std::size_t>(r)), static_cast<std::size_t>(c));
        fail(index(index(path, static_cast<std::size_t>(c)), static_cast<std::size_t>(r)),
             "a symmetric matrix, equal to " + upper.substr(path.size()) + " = " +
                 dump(json(m(r, c))),
             json(m(c, r)));
      }
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(m, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd eig = solver.eigenvalues();
  const double tol = 1e-12 * eig.cwiseAbs().maxCoeff();
  if (solver.info() != Eigen::Success || eig.minCoeff() < -tol) {
    std::ostringstream found;
    found.precision(6);
    found << "a matrix with eigenvalue " << eig.minCoeff();
    fail_text(path, "a positive semi-definite matrix", found.str());
  }
  return m;
}

json parse_document(const std::string& json_text, const JsonReader& reader,
                    const std::string& file_label) {
  const auto position = [&](std::size_t offset) {
    const auto [line, column] = input_checks::line_column(json_text, offset);
    return "line " + std::to_string(line) + ", column " + std::to_string(column);
  };
  // Before the parser: nlohmann recurses once per level, and a key given twice would be
  // silently dropped.
  if (const auto problem = input_checks::check_json_text(json_text)) {
    reader.fail_text(problem->path, problem->expected,
                     problem->found + " at " + position(problem->offset));
  }
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::parse_error& error) {
    // byte counts the characters read, the offending one included.
    throw ScenarioError(file_label + ": not valid JSON at " +
                        position(error.byte > 0 ? error.byte - 1 : 0) + ": " +
                        parse_error_reason(error));
  } catch (const json::out_of_range& error) {
    // A number too large for a double ("number overflow parsing '1e999'") carries no
    // position; find the number's text to give one. The reason is shortened for the
    // message only after the number is found, since a long number is cut there.
    const std::string what = error.what();
    std::size_t offset = 0;
    const std::size_t open = what.find('\''), close = what.rfind('\'');
    if (open != std::string::npos && close > open + 1) {
      offset = number_offset(json_text, what.substr(open + 1, close - open - 1));
    }
    throw ScenarioError(file_label + ": not valid JSON at " + position(offset) + ": " +
                        parse_error_reason(error));
  } catch (const json::exception& error) {
    throw ScenarioError(file_label + ": not valid JSON: " + parse_error_reason(error));
  }
  return doc;
}

std::optional<Eigen::MatrixXd> read_std_or_cov(const JsonReader& reader, const json& object,
                                               const std::string& section, const std::string& base,
                                               int size, const std::string& shape) {
  const std::string std_key = base + "_std", cov_key = base + "_cov";
  const json* std_value = find(object, std_key);
  const json* cov_value = find(object, cov_key);
  const std::string std_path = join(section, std_key), cov_path = join(section, cov_key);
  if (std_value && cov_value) {
    reader.fail_text(cov_path, "either " + std_path + " or " + cov_path,
                     "both " + std_path + " and " + cov_path);
  }
  if (std_value) {
    const Eigen::VectorXd sigma = reader.vector(
        *std_value, std_path, static_cast<std::size_t>(size), shape, "a number >= 0", non_negative);
    return Eigen::MatrixXd(sigma.cwiseProduct(sigma).asDiagonal());
  }
  if (cov_value) return reader.covariance(*cov_value, cov_path, size);
  return std::nullopt;
}

}  // namespace slamlab::scenario_input
