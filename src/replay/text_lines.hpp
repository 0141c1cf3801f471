#pragma once

// Line splitting shared by the readers (private to src/replay).

#include <string>
#include <string_view>
#include <vector>

namespace slamlab::replay_detail {

// One non-empty, non-comment line of a text file, split on blanks and tabs.
struct TextLine {
  int number = 0;                   // 1-based, counting every line of the file
  std::vector<std::string> fields;  // owned: short, so kept in place (SSO)
};

// The whole file, or ReplayInputError naming it when it cannot be opened.
std::string read_text_file(const std::string& path);

// Splits text into lines (LF or CRLF), drops blank lines and lines whose first non-blank
// character is '#', and splits the rest on spaces and tabs.
std::vector<TextLine> split_lines(const std::string& text);

// A number of a line, or ReplayInputError naming path, line and column.
double parse_double(const std::string& path, const TextLine& line, std::size_t column);
int parse_int(const std::string& path, const TextLine& line, std::size_t column);
// A number of a line for which in_range holds, or ReplayInputError naming path, line and
// column, with "expected <expected>".
double parse_double_in(const std::string& path, const TextLine& line, std::size_t column,
                       bool (*in_range)(double), const std::string& expected);
// A coordinate (input_checks::coordinate_in_range) and a distance from 0 to the same bound.
double parse_coordinate(const std::string& path, const TextLine& line, std::size_t column);
double parse_distance(const std::string& path, const TextLine& line, std::size_t column);
// ReplayInputError unless the line has exactly `columns` fields.
void expect_columns(const std::string& path, const TextLine& line, std::size_t columns);

// The data lines of one file of a dataset folder, with the file's path for the messages.
struct DataFile {
  std::string path;
  std::vector<TextLine> lines;
};
// read_text_file and split_lines of dir/file.
DataFile load_data_file(const std::string& dir, const std::string& file);

}  // namespace slamlab::replay_detail
