#include "render/polyline.hpp"

#include <algorithm>
#include <cmath>

namespace slamlab::render {

std::vector<PixelPoint> simplify_polyline(const std::vector<PixelPoint>& points,
                                          double tolerance_px) {
  if (points.size() <= 2) return points;
  std::vector<PixelPoint> kept;
  kept.push_back(points.front());
  PixelPoint anchor = points.front();
  bool constrained = false;
  double base = 0.0, lo = 0.0, hi = 0.0;  // the cone, as angles relative to base [rad]
  double farthest = 0.0;                  // from the anchor, of the points the cone covers
  for (std::size_t i = 1; i < points.size(); ++i) {
    const PixelPoint& p = points[i];
    const double dx = p.x_px - anchor.x_px, dy = p.y_px - anchor.y_px;
    const double d = std::hypot(dx, dy);
    if (d <= tolerance_px && !constrained) continue;  // still on the anchor
    const double angle = std::atan2(dy, dx);
    double relative = constrained ? std::remainder(angle - base, 2 * M_PI) : 0.0;
    const bool inside =
        !constrained || (relative >= lo && relative <= hi && d >= farthest - tolerance_px);
    if (!inside) {
      anchor = points[i - 1];
      kept.push_back(anchor);
      constrained = false;
      const double ax = p.x_px - anchor.x_px, ay = p.y_px - anchor.y_px;
      if (std::hypot(ax, ay) <= tolerance_px) {
        farthest = 0.0;
        continue;
      }
      relative = 0.0;
    }
    if (!constrained) {
      base = std::atan2(p.y_px - anchor.y_px, p.x_px - anchor.x_px);
      lo = -M_PI;
      hi = M_PI;
      farthest = 0.0;
      constrained = true;
    }
    const double distance = std::hypot(p.x_px - anchor.x_px, p.y_px - anchor.y_px);
    if (distance > tolerance_px) {
      const double half = std::asin(tolerance_px / distance);
      lo = std::max(lo, relative - half);
      hi = std::min(hi, relative + half);
    }
    farthest = std::max(farthest, distance);
  }
  kept.push_back(points.back());
  return kept;
}

std::vector<PixelPoint> thin_for_drawing(const std::vector<PixelPoint>& points) {
  std::vector<PixelPoint> kept = simplify_polyline(points, kPolylineTolerancePx);
  for (PixelPoint& p : kept) p = {std::round(p.x_px * 4.0) / 4.0, std::round(p.y_px * 4.0) / 4.0};
  return kept;
}

void append_polyline(cairo_t* cr, const std::vector<PixelPoint>& points) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i == 0)
      cairo_move_to(cr, points[i].x_px, points[i].y_px);
    else
      cairo_line_to(cr, points[i].x_px, points[i].y_px);
  }
}

}  // namespace slamlab::render
