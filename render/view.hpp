#pragma once

// The world-to-pixel mapping every drawing function takes as a parameter: metres to device
// units with equal scale on both axes and y pointing up in the world, down on the page.

#include <Eigen/Core>
#include <vector>

namespace slamlab::render {

struct PixelRect {
  double x_px = 0.0, y_px = 0.0, width_px = 0.0, height_px = 0.0;
  double right() const { return x_px + width_px; }
  double bottom() const { return y_px + height_px; }
};

// An axis-aligned box in the world, metres.
struct WorldBounds {
  double min_x_m = 0.0, min_y_m = 0.0, max_x_m = 0.0, max_y_m = 0.0;
  bool empty = true;
  void include(const Eigen::Vector2d& point_m);
  void include_circle(const Eigen::Vector2d& center_m, double radius_m);
  double width_m() const { return max_x_m - min_x_m; }
  double height_m() const { return max_y_m - min_y_m; }
};

struct WorldToPixel {
  double scale_px_per_m = 1.0;
  double origin_x_px = 0.0;  // pixel of the world origin
  double origin_y_px = 0.0;

  Eigen::Vector2d operator()(const Eigen::Vector2d& point_m) const {
    return {origin_x_px + scale_px_per_m * point_m.x(), origin_y_px - scale_px_per_m * point_m.y()};
  }
  Eigen::Vector2d to_world(const Eigen::Vector2d& pixel) const {
    return {(pixel.x() - origin_x_px) / scale_px_per_m, (origin_y_px - pixel.y()) / scale_px_per_m};
  }
  // The world box that the pixel rectangle shows.
  WorldBounds visible(const PixelRect& rect) const;
};

// Fits the bounds, grown by margin_fraction of their larger side on every side, into the
// rectangle with equal scale, centred. Degenerate bounds get a 1 m box.
WorldToPixel fit_world_to_pixel(WorldBounds bounds, const PixelRect& rect,
                                double margin_fraction = 0.06);

}  // namespace slamlab::render
