#include "render/polyline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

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

std::vector<std::size_t> separated_markers(const std::vector<PixelPoint>& centres,
                                           double min_distance_px) {
  std::vector<std::size_t> kept;
  if (!(min_distance_px > 0)) {
    for (std::size_t i = 0; i < centres.size(); ++i)
      if (std::isfinite(centres[i].x_px) && std::isfinite(centres[i].y_px)) kept.push_back(i);
    return kept;
  }
  // Kept markers by cell; one closer than min_distance_px lies in the 3 x 3 cells around.
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> by_cell;
  const auto cell_of = [min_distance_px](double v) {
    // Far off-canvas centres share the edge cells: they are clipped anyway.
    return static_cast<std::int64_t>(std::floor(std::clamp(v / min_distance_px, -1e9, 1e9)));
  };
  const auto key = [](std::int64_t cx, std::int64_t cy) {
    return (static_cast<std::uint64_t>(cx) << 32) ^ (static_cast<std::uint64_t>(cy) & 0xffffffffu);
  };
  const double limit2 = min_distance_px * min_distance_px;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const PixelPoint& p = centres[i];
    if (!std::isfinite(p.x_px) || !std::isfinite(p.y_px)) continue;
    const std::int64_t cx = cell_of(p.x_px), cy = cell_of(p.y_px);
    bool covered = false;
    for (std::int64_t dx = -1; dx <= 1 && !covered; ++dx) {
      for (std::int64_t dy = -1; dy <= 1 && !covered; ++dy) {
        const auto it = by_cell.find(key(cx + dx, cy + dy));
        if (it == by_cell.end()) continue;
        for (const std::size_t j : it->second) {
          const double ex = centres[j].x_px - p.x_px, ey = centres[j].y_px - p.y_px;
          if (ex * ex + ey * ey < limit2) {
            covered = true;
            break;
          }
        }
      }
    }
    if (covered) continue;
    kept.push_back(i);
    by_cell[key(cx, cy)].push_back(i);
  }
  return kept;
}

}  // namespace slamlab::render
