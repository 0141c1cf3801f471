#include "io/input_checks.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_set>

namespace slamlab::input_checks {
namespace {

std::string hex_escape(unsigned char byte) {
  static const char* const kDigits = "0123456789abcdef";
  return std::string{'\\', 'x', kDigits[byte >> 4], kDigits[byte & 0x0F]};
}

// The length of the valid UTF-8 sequence starting at text[i] (2 to 4), or 0 when the bytes
// there are not one: overlong forms, surrogates and code points past U+10FFFF are refused.
std::size_t utf8_sequence_length(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  std::size_t length = 0;
  unsigned char low = 0x80, high = 0xBF;  // the allowed range of the second byte
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    if (lead == 0xE0) low = 0xA0;
    if (lead == 0xED) high = 0x9F;
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    if (lead == 0xF0) low = 0x90;
    if (lead == 0xF4) high = 0x8F;
  } else {
    return 0;
  }
  if (i + length > text.size()) return 0;
  if (byte(i + 1) < low || byte(i + 1) > high) return 0;
  for (std::size_t k = 2; k < length; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
  }
  return length;
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// A key of the JSON text as written, for a path: as it is when plain, quoted otherwise.
std::string path_key(std::string_view key) {
  const bool plain = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u > 0x20 && u < 0x7F && c != '"' && c != '\\' && c != '.' && c != '[';
  });
  return plain ? std::string(key) : quoted(key);
}

}  // namespace

std::string printable(std::string_view text, std::size_t max_chars) {
  std::string out;
  out.reserve(std::min(text.size(), max_chars) + 8);
  std::size_t chars = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    if (chars == max_chars) return out + "...";
    ++chars;
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20 || c == 0x7F) {
      out += hex_escape(c);
    } else if (c < 0x80) {
      out += static_cast<char>(c);
    } else if (const std::size_t length = utf8_sequence_length(text, i); length == 0) {
      out += hex_escape(c);
    } else if (c == 0xC2 && static_cast<unsigned char>(text[i + 1]) < 0xA0) {
      // U+0080 to U+009F: C1 control codes, which terminals act on.
      out += "\\u00" + hex_escape(static_cast<unsigned char>(text[i + 1])).substr(2);
      i += 2;
      continue;
    } else {
      out.append(text.substr(i, length));
      i += length;
      continue;
    }
    ++i;
  }
  return out;
}

std::string quoted(std::string_view text, std::size_t max_chars) {
  return "\"" + printable(text, max_chars) + "\"";
}

std::optional<std::string> path_component_problem(std::string_view name) {
  if (name.empty()) return "an empty name";
  if (name == "." || name == "..") return quoted(name) + ", which names a folder reference";
  if (name.size() > kMaxNameBytes) {
    return "a name of " + std::to_string(name.size()) + " bytes, more than " +
           std::to_string(kMaxNameBytes);
  }
  for (std::size_t i = 0; i < name.size(); ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c == '/' || c == '\\') {
      return quoted(name) + ", with a '" + std::string(1, name[i]) + "' at byte " +
             std::to_string(i + 1);
    }
    if (c < 0x20 || c == 0x7F) {
      return quoted(name) + ", with a control character at byte " + std::to_string(i + 1);
    }
  }
  if (printable(name) != name) return quoted(name) + ", which is not UTF-8 text";
  return std::nullopt;
}

std::optional<std::uint64_t> step_count(double duration_s, double dt_s) {
  if (!std::isfinite(duration_s) || !std::isfinite(dt_s) || duration_s < 0.0 || dt_s <= 0.0) {
    return std::nullopt;
  }
  const double steps = std::floor(duration_s / dt_s + 1e-9);
  // Also false for a quotient that overflowed to infinity.
  if (!(steps <= static_cast<double>(kMaxSteps))) return std::nullopt;
  return static_cast<std::uint64_t>(steps);
}

bool coordinate_in_range(double x) { return std::isfinite(x) && std::abs(x) <= kMaxCoordinate_m; }

std::pair<std::size_t, std::size_t> line_column(std::string_view text, std::size_t offset) {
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

std::optional<JsonTextProblem> check_json_text(std::string_view text) {
  struct Frame {
    bool is_object = false;
    bool expect_key = false;    // object: the next string is a key
    bool expect_value = false;  // list: the next token starts an element
    std::string_view key;       // object: the key being read
    std::size_t count = 0;      // list: elements begun so far
    std::unordered_set<std::string_view> keys;
  };
  std::vector<Frame> frames;
  const auto path = [&frames] {
    std::string out;
    for (const Frame& frame : frames) {
      if (frame.is_object) {
        if (!frame.key.empty() || !frame.keys.empty()) {
          out += (out.empty() ? "" : ".") + path_key(frame.key);
        }
      } else if (frame.count > 0) {
        out += "[" + std::to_string(frame.count - 1) + "]";
      }
    }
    return out;
  };
  // Counts an element of the innermost list; false when the list is then too long.
  const auto begin_value = [&frames] {
    if (frames.empty() || frames.back().is_object || !frames.back().expect_value) return true;
    frames.back().expect_value = false;
    return ++frames.back().count <= kMaxArrayElements;
  };
  const auto too_long = [&](std::size_t at) {
    return JsonTextProblem{at, path(),
                           "a list of at most " + std::to_string(kMaxArrayElements) + " elements",
                           "a longer list"};
  };

  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (is_blank(c)) continue;
    switch (c) {
      case '"': {
        std::size_t end = i + 1;
        while (end < text.size() && text[end] != '"') end += text[end] == '\\' ? 2 : 1;
        end = std::min(end, text.size());
        const std::string_view body = text.substr(i + 1, end - i - 1);
        if (!begin_value()) return too_long(i);
        if (body.size() > kMaxStringBytes) {
          return JsonTextProblem{
              i, path(), "a string of at most " + std::to_string(kMaxStringBytes) + " bytes",
              "a string of " + std::to_string(body.size()) + " bytes"};
        }
        if (!frames.empty() && frames.back().is_object && frames.back().expect_key) {
          Frame& top = frames.back();
          top.expect_key = false;
          top.key = body;
          if (!top.keys.insert(body).second) {
            return JsonTextProblem{i, path(), "each key once in its object", "it twice"};
          }
        }
        i = end;
        break;
      }
      case '{':
      case '[':
        if (!begin_value()) return too_long(i);
        if (frames.size() >= kMaxNestingDepth) {
          return JsonTextProblem{i, path(),
                                 "lists and objects nested at most " +
                                     std::to_string(kMaxNestingDepth) + " levels deep",
                                 "deeper nesting"};
        }
        frames.emplace_back();
        frames.back().is_object = c == '{';
        frames.back().expect_key = c == '{';
        frames.back().expect_value = c == '[';
        break;
      case '}':
      case ']':
        if (!frames.empty()) frames.pop_back();
        break;
      case ',':
        if (!frames.empty()) {
          frames.back().expect_key = frames.back().is_object;
          frames.back().expect_value = !frames.back().is_object;
        }
        break;
      case ':':
        break;
      default:
        if (!begin_value()) return too_long(i);
        break;
    }
  }
  return std::nullopt;
}

}  // namespace slamlab::input_checks
