#include "replay/text_lines.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/input_checks.hpp"
#include "replay/input_error.hpp"

namespace slamlab::replay_detail {

std::string read_text_file(const std::string& path) {
  // A folder opens as a stream that reads as empty: refuse it by name instead.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ReplayInputError(path, 0, "expected a file, found a folder");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReplayInputError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ReplayInputError(path, 0, "read failed");
  return text.str();
}

std::vector<TextLine> split_lines(const std::string& text) {
  std::vector<TextLine> lines;
  std::string_view rest(text);
  int number = 0;
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    std::string_view line = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
    ++number;
    // MRCLAM files end their lines with CR LF; a CR anywhere else is a blank as well.
    TextLine out;
    out.number = number;
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
      if (j > i) out.fields.emplace_back(line.substr(i, j - i));
      i = j;
    }
    if (out.fields.empty() || out.fields.front().front() == '#') continue;
    lines.push_back(std::move(out));
  }
  return lines;
}

void expect_columns(const std::string& path, const TextLine& line, std::size_t columns) {
  if (line.fields.size() != columns) {
    throw ReplayInputError(path, line.number,
                           "expected " + std::to_string(columns) + " columns, found " +
                               std::to_string(line.fields.size()));
  }
}

double parse_double(const std::string& path, const TextLine& line, std::size_t column) {
  const std::string& f = line.fields.at(column);
  double value = 0.0;
  const char* begin = f.data();
  if (!f.empty() && f.front() == '+') ++begin;
  auto [end, ec] = std::from_chars(begin, f.data() + f.size(), value);
  if (ec != std::errc() || end != f.data() + f.size() || !std::isfinite(value)) {
    throw ReplayInputError(path, line.number,
                           "column " + std::to_string(column + 1) +
                               ": expected a finite number, found " + input_checks::quoted(f));
  }
  return value;
}

int parse_int(const std::string& path, const TextLine& line, std::size_t column) {
  const std::string& f = line.fields.at(column);
  int value = 0;
  auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), value);
  if (ec != std::errc() || end != f.data() + f.size()) {
    throw ReplayInputError(path, line.number,
                           "column " + std::to_string(column + 1) +
                               ": expected an integer, found " + input_checks::quoted(f));
  }
  return value;
}

double parse_double_in(const std::string& path, const TextLine& line, std::size_t column,
                       bool (*in_range)(double), const std::string& expected) {
  const double value = parse_double(path, line, column);
  if (!in_range(value)) {
    throw ReplayInputError(path, line.number,
                           "column " + std::to_string(column + 1) + ": expected " + expected +
                               ", found " + input_checks::quoted(line.fields[column]));
  }
  return value;
}

double parse_coordinate(const std::string& path, const TextLine& line, std::size_t column) {
  return parse_double_in(path, line, column, input_checks::coordinate_in_range,
                         input_checks::kCoordinateRule);
}

double parse_distance(const std::string& path, const TextLine& line, std::size_t column) {
  return parse_double_in(
      path, line, column, [](double x) { return x >= 0.0 && input_checks::coordinate_in_range(x); },
      "a number from 0 to 1e6");
}

DataFile load_data_file(const std::string& dir, const std::string& file) {
  DataFile f;
  f.path = (std::filesystem::path(dir) / file).string();
  f.lines = split_lines(read_text_file(f.path));
  return f;
}

}  // namespace slamlab::replay_detail
