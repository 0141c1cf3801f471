#pragma once

// A small plotting module on Cairo: nice ticks, linear and log axes, line series,
// shaded envelopes, points, legend. No packaged C++ plotting library exists on Debian 12.

#include <cairo.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "render/style.hpp"
#include "render/view.hpp"

namespace slamlab::render {

// Heckbert's "nice numbers" (Graphics Gems, 1990): tick values 1, 2 or 5 times a power of
// ten, covering [lo, hi] with about target_count intervals.
double nice_number(double value, bool round);
std::vector<double> nice_ticks(double lo, double hi, int target_count = 6);
double nice_tick_step(double lo, double hi, int target_count = 6);
// Decade ticks (and 2, 5 between when the range is narrow) for a log axis.
std::vector<double> log_ticks(double lo, double hi);
// Tick label with as many decimals as the step needs ("0.25", "10", "-1.5").
std::string format_tick(double value, double step);

// A data axis mapped onto a pixel span; pixel_lo is where data_lo lands (for y: the bottom).
struct Axis {
  double data_lo = 0.0, data_hi = 1.0;
  double pixel_lo = 0.0, pixel_hi = 1.0;
  bool log = false;
  double to_pixel(double value) const;
};

struct Series {
  enum class Kind { kLine, kBand, kPoints };
  Kind kind = Kind::kLine;
  std::string label;  // empty: not in the legend
  Rgba colour;
  std::vector<double> x, y;
  std::vector<double> y_lo, y_hi;  // kBand: filled between, with thin edges
  double line_width_px = 1.6;
  bool dashed = false;
  std::vector<double> dash_px;  // kLine: this dash pattern (wins over `dashed`); empty: none
  PointShape point_shape = PointShape::kCircle;  // kPoints
  double point_radius_px = 3.5;
};

struct PlotSpec {
  std::string title;
  std::string x_label;  // with unit, e.g. "time [s]"
  std::string y_label;
  std::vector<Series> series;
  bool log_y = false;
  bool log_x = false;        // decade ticks; x values <= 0 are not drawn
  bool symmetric_y = false;  // y range symmetric about 0 (errors)
  std::optional<double> x_min, x_max, y_min, y_max;
  std::string note;  // small text at the top right of the panel, e.g. "band: 95% chi2(3)"
  bool legend = true;
  bool decimate = true;  // false: every point is drawn (the reference decimation is checked on)
};

// Where a plot goes and how its data map to pixels (computed once, testable).
struct PlotLayout {
  PixelRect panel;  // the whole panel incl. labels
  PixelRect data;   // the framed data rectangle
  Axis x, y;
  std::vector<double> x_ticks, y_ticks;
  double x_step = 1.0, y_step = 1.0;
};

// M4 aggregation (Jugel et al., "M4: A Visualization-Oriented Time Series Data Aggregation",
// VLDB 2014): of consecutive points that fall into one pixel column of x_axis, keep the
// first, the last, the lowest and the highest, in their order. A line through those
// rasterizes like the line through all of them, so a plot costs its pixels, not its steps.
// Points the plot cannot show (non-finite, or y <= 0 on a log axis) are kept as gaps.
// Returns the indices kept, ascending.
std::vector<std::size_t> m4_indices(const double* x, const double* y, std::size_t n,
                                    const Axis& x_axis, const Axis& y_axis);

PlotLayout layout_plot(const PlotSpec& spec, const PixelRect& panel, double font_px = 14.0);
void draw_plot(cairo_t* cr, const PlotSpec& spec, const PlotLayout& layout, double font_px = 14.0);

// Legend box: one row per (label, colour, style); top-right corner at (right_px, top_px).
struct LegendEntry {
  enum class Symbol { kLine, kDashed, kBand, kPoint, kSquare, kCircle, kRay, kRing };
  LegendEntry() = default;
  LegendEntry(std::string label_text, Rgba symbol_colour, Symbol kind = Symbol::kLine)
      : label(std::move(label_text)), colour(symbol_colour), symbol(kind) {}
  std::string label;
  Rgba colour;
  Symbol symbol = Symbol::kLine;
  std::vector<double> dash;                      // kLine: its dash pattern; empty: solid
  PointShape point_shape = PointShape::kCircle;  // kPoint
};
// A filled point of the given shape centred at (x, y), as a path (not drawn).
void point_path(cairo_t* cr, PointShape shape, double x, double y, double radius);
void draw_legend(cairo_t* cr, const std::vector<LegendEntry>& entries, double right_px,
                 double top_px, double font_px);

}  // namespace slamlab::render
