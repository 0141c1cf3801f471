#pragma once

// The checks every reader applies in the same way (scenario, slamlab log, MRCLAM, run
// record): the input limits, names that become path components, step counts that cannot
// overflow, unique identities, bounded JSON structure, and message text that stays
// printable on a terminal. Each reader words its own message around these; the rules live
// here only, so that a value one reader refuses is refused by all.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace slamlab::input_checks {

// The limits, documented with their reasons in the README ("Input limits"). Each is checked
// before any work that its size decides.
inline constexpr std::uint64_t kMaxSteps = 10'000'000;  // a day at 100 Hz is 8,640,000 steps
inline constexpr std::size_t kMaxLandmarks = 1'000'000;
inline constexpr std::size_t kMaxWaypoints = 1'000'000;
inline constexpr int kMaxLoops = 1'000'000;
inline constexpr int kMaxParticles = 1'000'000;
inline constexpr std::size_t kMaxFilters = 32;  // more than the registry holds; each once
inline constexpr std::uint64_t kMaxFrames = 100'000;
inline constexpr std::size_t kMaxNameBytes = 255;                // NAME_MAX of Linux file systems
inline constexpr std::size_t kMaxStringBytes = 1 << 20;          // any other string: 1 MiB
inline constexpr std::size_t kMaxArrayElements = kMaxSteps + 1;  // one element per step
inline constexpr std::size_t kMaxNestingDepth = 64;              // the formats need fewer than 10
inline constexpr double kMaxCoordinate_m = 1e6;                  // 1000 km from the origin
inline constexpr std::size_t kMaxQuotedChars = 60;  // characters of a value in a message

// text with every control byte (C0, DEL) and every byte that is not part of valid UTF-8
// escaped (\n, \t, \r, \xNN), cut after max_chars characters with "..." appended. Backslashes
// are kept, so printable(printable(x)) == printable(x).
std::string printable(std::string_view text, std::size_t max_chars = std::string_view::npos);
// printable(text, max_chars) in double quotes, for the "found" part of a message.
std::string quoted(std::string_view text, std::size_t max_chars = kMaxQuotedChars);

// What a name that becomes one path component (an output folder, a run name) must be, for
// "expected ..." in messages.
inline constexpr const char* kPathComponentRule =
    "a name of 1 to 255 bytes of UTF-8 text, not \".\" or \"..\", without '/', '\\' or control "
    "characters (it names a folder)";
// Why name cannot be one path component ("empty", "a '/' at byte 3", ...), or nullopt.
std::optional<std::string> path_component_problem(std::string_view name);

// The number of steps of length dt_s that fit in duration_s (duration/dt rounded down, with
// a relative slack of 1e-9 so that 10 / 0.1 is 100), or nullopt when it is not finite or
// more than kMaxSteps. Computed in double and compared before any cast, so no input
// overflows an integer.
std::optional<std::uint64_t> step_count(double duration_s, double dt_s);

// Whether x is finite and |x| <= kMaxCoordinate_m, for "expected ..." in messages.
inline constexpr const char* kCoordinateRule = "a number from -1e6 to 1e6";
bool coordinate_in_range(double x);

// The first value given twice: {index of its first use, index of the second}.
template <typename T>
std::optional<std::pair<std::size_t, std::size_t>> first_duplicate(const std::vector<T>& values) {
  std::map<T, std::size_t> first_index;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto [it, inserted] = first_index.emplace(values[i], i);
    if (!inserted) return std::make_pair(it->second, i);
  }
  return std::nullopt;
}

// 1-based line and column (in characters, not bytes) of the byte at offset.
std::pair<std::size_t, std::size_t> line_column(std::string_view text, std::size_t offset);

// A breach of the structure limits in JSON text, found before a parser builds anything.
struct JsonTextProblem {
  std::size_t offset = 0;  // byte where it was found
  std::string path;        // JSON path to it ("a.b[2]"), empty at the top level
  std::string expected;    // for "expected <expected>, found <found>"
  std::string found;
};
// Scans text once, without recursion: nesting depth over kMaxNestingDepth, a string longer
// than kMaxStringBytes, a list longer than kMaxArrayElements, a key given twice in one object
// (keys compared as written). Syntax errors are left to the parser: nullopt when none of
// these is found.
std::optional<JsonTextProblem> check_json_text(std::string_view text);

}  // namespace slamlab::input_checks
