#include "record/number_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace slamlab {

namespace {

const char* non_finite(double value) {
  return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
}

}  // namespace

std::string format_double(double value) {
  if (!std::isfinite(value)) return non_finite(value);
  char buffer[64];
  // Shortest round-trip representation; std::to_chars gives the same text everywhere.
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  (void)ec;
  return std::string(buffer, end);
}

std::string format_significant(double value, int digits) {
  if (!std::isfinite(value)) return non_finite(value);
  if (value == 0.0) return "0";
  char buffer[64];
  // %#g keeps the trailing zeros (the digits stated) and the point, dropped when last.
  std::snprintf(buffer, sizeof buffer, "%#.*g", digits < 1 ? 1 : digits, value);
  std::size_t n = std::strlen(buffer);
  if (n > 0 && buffer[n - 1] == '.') buffer[--n] = '\0';
  return std::string(buffer, n);
}

std::string format_fixed(double value, int decimals) {
  if (!std::isfinite(value)) return non_finite(value);
  char buffer[400];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals < 0 ? 0 : decimals, value);
  std::string text(buffer);
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

std::string format_variance(double variance) {
  if (!std::isfinite(variance) || variance < 0) return format_double(variance);
  if (variance == 0.0) return "0";
  return format_double(std::sqrt(variance)) + "^2";
}

}  // namespace slamlab
