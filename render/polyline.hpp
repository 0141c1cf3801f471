#pragma once

// Polylines in pixels, thinned to what their pixels show: a long run draws as many points
// as its picture needs, not one per step.

#include <cairo.h>

#include <cstddef>
#include <vector>

namespace slamlab::render {

struct PixelPoint {
  double x_px = 0.0, y_px = 0.0;
};

// Leaves out the points that lie within tolerance_px of the segment replacing them: from the
// last point kept, every later point narrows the cone of directions that pass within the
// tolerance of it (sleeve fitting after Zhao and Saalfeld, 1997); the point before the first
// one outside the cone, or one doubling back, is kept and starts a new cone. One pass,
// constant work per point.
std::vector<PixelPoint> simplify_polyline(const std::vector<PixelPoint>& points,
                                          double tolerance_px);

// simplify_polyline one point at a time. Whether a point is kept is decided by the points up
// to the next one, so the simplification of any prefix is read off without redoing it: a
// path growing over a run's frames is simplified once, not once per frame.
class PolylineSimplifier {
 public:
  explicit PolylineSimplifier(double tolerance_px) : tolerance_px_(tolerance_px) {}
  void add(const PixelPoint& p);
  std::size_t size() const { return points_.size(); }
  // Equal to simplify_polyline of the first n points added (n <= size()).
  std::vector<PixelPoint> prefix(std::size_t n) const;

 private:
  double tolerance_px_;
  std::vector<PixelPoint> points_;
  std::vector<PixelPoint> kept_;
  std::vector<std::size_t> kept_at_;  // index of the point whose arrival decided each kept one
  PixelPoint anchor_;
  bool constrained_ = false;
  double base_ = 0.0, lo_ = 0.0, hi_ = 0.0;  // the cone, as angles relative to base [rad]
  double farthest_ = 0.0;                    // from the anchor, of the points the cone covers
};

// The thinning every picture uses: a tenth of a line's width at the narrowest, invisible.
constexpr double kPolylineTolerancePx = 0.125;

// The polyline as pictures draw it: simplified within kPolylineTolerancePx, then snapped to
// a quarter of a pixel (exact in Cairo's fixed point, so SVG and PDF write two decimals at
// most instead of six).
std::vector<PixelPoint> thin_for_drawing(const std::vector<PixelPoint>& points);
// The snapping of thin_for_drawing alone, for points already simplified.
std::vector<PixelPoint> snap_for_drawing(std::vector<PixelPoint> simplified);

// Markers (waypoints) as pictures draw them: a marker whose centre lies within
// min_distance_px of a marker already kept is left out, as the kept one covers most of it;
// markers further apart are all kept, in their order. A grid of min_distance_px cells makes
// it one pass, constant work per marker, so 100,000 waypoints draw as the few thousand their
// pixels can show. Non-finite points are left out. Returns the indices kept, ascending.
std::vector<std::size_t> separated_markers(const std::vector<PixelPoint>& centres,
                                           double min_distance_px);

// Adds the polyline to the current path (a move to its first point, lines to the others).
void append_polyline(cairo_t* cr, const std::vector<PixelPoint>& points);

}  // namespace slamlab::render
