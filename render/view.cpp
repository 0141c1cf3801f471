#include "render/view.hpp"

#include <algorithm>

namespace slamlab::render {

void WorldBounds::include(const Eigen::Vector2d& point_m) {
  if (!point_m.allFinite()) return;
  if (empty) {
    min_x_m = max_x_m = point_m.x();
    min_y_m = max_y_m = point_m.y();
    empty = false;
    return;
  }
  min_x_m = std::min(min_x_m, point_m.x());
  max_x_m = std::max(max_x_m, point_m.x());
  min_y_m = std::min(min_y_m, point_m.y());
  max_y_m = std::max(max_y_m, point_m.y());
}

void WorldBounds::include_circle(const Eigen::Vector2d& center_m, double radius_m) {
  include(center_m + Eigen::Vector2d(radius_m, radius_m));
  include(center_m - Eigen::Vector2d(radius_m, radius_m));
}

WorldBounds WorldToPixel::visible(const PixelRect& rect) const {
  WorldBounds bounds;
  bounds.include(to_world({rect.x_px, rect.y_px}));
  bounds.include(to_world({rect.right(), rect.bottom()}));
  return bounds;
}

WorldToPixel fit_world_to_pixel(WorldBounds bounds, const PixelRect& rect, double margin_fraction) {
  if (bounds.empty) bounds.include(Eigen::Vector2d::Zero());
  const double side_m = std::max({bounds.width_m(), bounds.height_m(), 1e-9});
  if (side_m < 1e-6) {  // a single point: show a 1 m box around it
    bounds.include(Eigen::Vector2d(bounds.min_x_m - 0.5, bounds.min_y_m - 0.5));
    bounds.include(Eigen::Vector2d(bounds.max_x_m + 0.5, bounds.max_y_m + 0.5));
  }
  const double margin_m = margin_fraction * std::max(bounds.width_m(), bounds.height_m());
  const double width_m = bounds.width_m() + 2 * margin_m;
  const double height_m = bounds.height_m() + 2 * margin_m;
  WorldToPixel view;
  view.scale_px_per_m = std::min(rect.width_px / width_m, rect.height_px / height_m);
  const double center_x_m = 0.5 * (bounds.min_x_m + bounds.max_x_m);
  const double center_y_m = 0.5 * (bounds.min_y_m + bounds.max_y_m);
  view.origin_x_px = rect.x_px + 0.5 * rect.width_px - view.scale_px_per_m * center_x_m;
  view.origin_y_px = rect.y_px + 0.5 * rect.height_px + view.scale_px_per_m * center_y_m;
  return view;
}

}  // namespace slamlab::render
