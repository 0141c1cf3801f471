#include "record/number_text.hpp"

#include <charconv>
#include <cmath>

namespace slamlab {

std::string format_double(double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  char buffer[64];
  // Shortest round-trip representation; std::to_chars gives the same text everywhere.
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  (void)ec;
  return std::string(buffer, end);
}

}  // namespace slamlab
