#include "render/polyline.hpp"

#include <algorithm>
#include <cmath>

namespace slamlab::render {

std::vector<PixelPoint> simplify_polyline(const std::vector<PixelPoint>& points,
                                          double tolerance_px) {
  if (points.size() <= 2) return points;
  PolylineSimplifier simplifier(tolerance_px);
  for (const PixelPoint& p : points) simplifier.add(p);
  return simplifier.prefix(points.size());
}

void PolylineSimplifier::add(const PixelPoint& p) {
  points_.push_back(p);
  const std::size_t i = points_.size() - 1;
  if (i == 0) {
    anchor_ = p;
    kept_.push_back(p);
    kept_at_.push_back(0);
    return;
  }
  const double tolerance_px = tolerance_px_;
  const double dx = p.x_px - anchor_.x_px, dy = p.y_px - anchor_.y_px;
  const double d = std::hypot(dx, dy);
  if (d <= tolerance_px && !constrained_) return;  // still on the anchor
  const double angle = std::atan2(dy, dx);
  double relative = constrained_ ? std::remainder(angle - base_, 2 * M_PI) : 0.0;
  const bool inside =
      !constrained_ || (relative >= lo_ && relative <= hi_ && d >= farthest_ - tolerance_px);
  if (!inside) {
    anchor_ = points_[i - 1];
    kept_.push_back(anchor_);
    kept_at_.push_back(i);
    constrained_ = false;
    const double ax = p.x_px - anchor_.x_px, ay = p.y_px - anchor_.y_px;
    if (std::hypot(ax, ay) <= tolerance_px) {
      farthest_ = 0.0;
      return;
    }
    relative = 0.0;
  }
  if (!constrained_) {
    base_ = std::atan2(p.y_px - anchor_.y_px, p.x_px - anchor_.x_px);
    lo_ = -M_PI;
    hi_ = M_PI;
    farthest_ = 0.0;
    constrained_ = true;
  }
  const double distance = std::hypot(p.x_px - anchor_.x_px, p.y_px - anchor_.y_px);
  if (distance > tolerance_px) {
    const double half = std::asin(tolerance_px / distance);
    lo_ = std::max(lo_, relative - half);
    hi_ = std::min(hi_, relative + half);
  }
  farthest_ = std::max(farthest_, distance);
}

std::vector<PixelPoint> PolylineSimplifier::prefix(std::size_t n) const {
  n = std::min(n, points_.size());
  if (n <= 2) return {points_.begin(), points_.begin() + static_cast<std::ptrdiff_t>(n)};
  // The points kept while the first n arrived, then the last of them.
  const auto end = std::upper_bound(kept_at_.begin(), kept_at_.end(), n - 1);
  std::vector<PixelPoint> kept(kept_.begin(), kept_.begin() + (end - kept_at_.begin()));
  kept.push_back(points_[n - 1]);
  return kept;
}

std::vector<PixelPoint> thin_for_drawing(const std::vector<PixelPoint>& points) {
  return snap_for_drawing(simplify_polyline(points, kPolylineTolerancePx));
}

std::vector<PixelPoint> snap_for_drawing(std::vector<PixelPoint> simplified) {
  for (PixelPoint& p : simplified)
    p = {std::round(p.x_px * 4.0) / 4.0, std::round(p.y_px * 4.0) / 4.0};
  return simplified;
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
