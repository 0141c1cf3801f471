#include "render/style.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace slamlab::render {

std::string Rgba::css() const {
  auto byte = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", byte(r), byte(g), byte(b));
  return text;
}

Rgba filter_colour(const std::string& filter_name, int index) {
  if (filter_name == "ekf") return Rgba::hex(0x0072b2);  // blue
  if (filter_name == "ukf") return Rgba::hex(0xd55e00);  // vermillion
  static const std::array<Rgba, 4> others = {Rgba::hex(0xcc79a7), Rgba::hex(0x7b3294),
                                             Rgba::hex(0x009e73), Rgba::hex(0x56b4e9)};
  return others[static_cast<std::size_t>(index < 0 ? 0 : index) % others.size()];
}

}  // namespace slamlab::render
