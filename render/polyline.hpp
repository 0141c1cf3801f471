#pragma once

// Polylines in pixels, thinned to what their pixels show: a long run draws as many points
// as its picture needs, not one per step.

#include <cairo.h>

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

// The thinning every picture uses: a tenth of a line's width at the narrowest, invisible.
constexpr double kPolylineTolerancePx = 0.125;

// The polyline as pictures draw it: simplified within kPolylineTolerancePx, then snapped to
// a quarter of a pixel (exact in Cairo's fixed point, so SVG and PDF write two decimals at
// most instead of six).
std::vector<PixelPoint> thin_for_drawing(const std::vector<PixelPoint>& points);

// Adds the polyline to the current path (a move to its first point, lines to the others).
void append_polyline(cairo_t* cr, const std::vector<PixelPoint>& points);

}  // namespace slamlab::render
