#include "scenario/json_reader.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <set>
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

// Finds the first key given twice in one object: JSON allows it, nlohmann keeps the last,
// and a silently dropped value is the kind of slip validation is there to catch.
class DuplicateKeyFinder {
 public:
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        begin_value();
        frames_.push_back(Frame{true, {}, {}, 0});
        break;
      case json::parse_event_t::array_start:
        begin_value();
        frames_.push_back(Frame{false, {}, {}, 0});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames_.empty()) frames_.pop_back();
        break;
      case json::parse_event_t::key:
        if (!frames_.empty() && parsed.is_string()) {
          Frame& top = frames_.back();
          top.key = parsed.get<std::string>();
          if (!top.keys.insert(top.key).second && !duplicate_) duplicate_ = path();
        }
        break;
      case json::parse_event_t::value:
        begin_value();
        break;
    }
    return true;
  }

  const std::optional<std::string>& duplicate() const { return duplicate_; }

 private:
  struct Frame {
    bool is_object;
    std::set<std::string> keys;
    std::string key;    // object: the key being read
    std::size_t count;  // array: elements begun so far
  };

  void begin_value() {
    if (!frames_.empty() && !frames_.back().is_object) ++frames_.back().count;
  }

  std::string path() const {
    std::string out;
    for (const Frame& frame : frames_) {
      if (frame.is_object) {
        out = join(out, frame.key);
      } else if (frame.count > 0) {
        out = index(out, frame.count - 1);
      }
    }
    return out;
  }

  std::vector<Frame> frames_;
  std::optional<std::string> duplicate_;
};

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
  switch (value.type()) {
    case json::value_t::string:
      return "the string " + shorten(dump(value), kMaxShown);
    case json::value_t::array: {
      std::string text = dump(value);
      if (text.size() <= kMaxShown) return text;
      return "a list of " + std::to_string(value.size()) + " elements " + shorten(text, kMaxShown);
    }
    case json::value_t::object: {
      std::string text = dump(value);
      if (text.size() <= kMaxShown) return "the object " + text;
      return "an object " + shorten(text, kMaxShown);
    }
    default:
      return dump(value);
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

// 1-based line and column (in characters, not bytes) of the byte at offset.
std::pair<std::size_t, std::size_t> line_column(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      column = 1;
    } else if ((c & 0xC0) != 0x80) {  // UTF-8 continuation bytes are part of one character
      ++column;
    }
  }
  return {line, column};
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
  json doc;
  DuplicateKeyFinder duplicates;
  try {
    doc = json::parse(json_text, std::ref(duplicates));
  } catch (const json::parse_error& error) {
    // byte counts the characters read, the offending one included.
    const std::size_t offset = error.byte > 0 ? error.byte - 1 : 0;
    const auto [line, column] = line_column(json_text, offset);
    throw ScenarioError(file_label + ": not valid JSON at line " + std::to_string(line) +
                        ", column " + std::to_string(column) + ": " + parse_error_reason(error));
  } catch (const json::out_of_range& error) {
    // A number too large for a double ("number overflow parsing '1e999'") carries no
    // position; find the number's text to give one.
    const std::string reason = parse_error_reason(error);
    std::size_t offset = 0;
    const std::size_t open = reason.find('\''), close = reason.rfind('\'');
    if (open != std::string::npos && close > open + 1) {
      offset =
          std::min(json_text.find(reason.substr(open + 1, close - open - 1)), json_text.size());
    }
    const auto [line, column] = line_column(json_text, offset);
    throw ScenarioError(file_label + ": not valid JSON at line " + std::to_string(line) +
                        ", column " + std::to_string(column) + ": " + reason);
  } catch (const json::exception& error) {
    throw ScenarioError(file_label + ": not valid JSON: " + parse_error_reason(error));
  }
  if (duplicates.duplicate()) {
    reader.fail_text(*duplicates.duplicate(), "each key once in its object", "it twice");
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
