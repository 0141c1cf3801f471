#include "render/style.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "core/estimator_registry.hpp"

namespace slamlab::render {

std::string Rgba::css() const {
  auto byte = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", byte(r), byte(g), byte(b));
  return text;
}

Rgba filter_colour(const std::string& filter_name, int index) {
  const EstimatorInfo* info = find_estimator(filter_name);
  if (info && info->colour_rgb) return Rgba::hex(*info->colour_rgb);
  static const std::array<Rgba, 4> others = {Rgba::hex(0xcc79a7), Rgba::hex(0x7b3294),
                                             Rgba::hex(0x009e73), Rgba::hex(0x56b4e9)};
  return others[static_cast<std::size_t>(index < 0 ? 0 : index) % others.size()];
}

std::vector<double> series_dash(int position) {
  switch (position < 0 ? 0 : position % 4) {
    case 0:
      return {};
    case 1:
      return {7.0, 3.5};
    case 2:
      return {1.6, 2.6};
    default:
      return {7.0, 2.6, 1.6, 2.6};
  }
}

PointShape series_point_shape(int position) {
  static const PointShape shapes[] = {PointShape::kCircle, PointShape::kSquare,
                                      PointShape::kTriangle, PointShape::kDiamond};
  return shapes[position < 0 ? 0 : position % 4];
}

}  // namespace slamlab::render
