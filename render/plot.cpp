#include "render/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "render/cairo_util.hpp"
#include "render/polyline.hpp"

namespace slamlab::render {

double nice_number(double value, bool round) {
  if (!(value > 0) || !std::isfinite(value)) return 1.0;
  const double exponent = std::floor(std::log10(value));
  const double fraction = value / std::pow(10.0, exponent);
  double nice;
  if (round) {
    nice = fraction < 1.5 ? 1 : fraction < 3 ? 2 : fraction < 7 ? 5 : 10;
  } else {
    nice = fraction <= 1 ? 1 : fraction <= 2 ? 2 : fraction <= 5 ? 5 : 10;
  }
  return nice * std::pow(10.0, exponent);
}

double nice_tick_step(double lo, double hi, int target_count) {
  if (!(hi > lo)) return 1.0;
  const double range = nice_number(hi - lo, false);
  return nice_number(range / std::max(1, target_count), true);
}

std::vector<double> nice_ticks(double lo, double hi, int target_count) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double step = nice_tick_step(lo, hi, target_count);
  const double first = std::ceil(lo / step - 1e-9);
  const double last = std::floor(hi / step + 1e-9);
  for (double i = first; i <= last; i += 1.0) {
    double value = i * step;
    if (std::abs(value) < step * 1e-9) value = 0.0;  // no "-0"
    ticks.push_back(value);
  }
  return ticks;
}

std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(lo > 0) || !(hi > lo)) return ticks;
  const int first = static_cast<int>(std::floor(std::log10(lo)));
  const int last = static_cast<int>(std::ceil(std::log10(hi)));
  const bool narrow = last - first <= 2;
  for (int e = first; e <= last; ++e) {
    for (double m : {1.0, 2.0, 5.0}) {
      if (m != 1.0 && !narrow) continue;
      const double value = m * std::pow(10.0, e);
      if (value >= lo * (1 - 1e-9) && value <= hi * (1 + 1e-9)) ticks.push_back(value);
    }
  }
  return ticks;
}

std::string format_tick(double value, double step) {
  int decimals = 0;
  if (step > 0 && step < 1) decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  // A step of 0.25 or 2.5 needs one digit more than its power of ten.
  const double scaled = step * std::pow(10.0, decimals);
  if (std::abs(scaled - std::round(scaled)) > 1e-6) ++decimals;
  decimals = std::clamp(decimals, 0, 9);
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value == 0 ? 0.0 : value);
  return text;
}

double Axis::to_pixel(double value) const {
  double a = data_lo, b = data_hi, v = value;
  if (log) {
    a = std::log10(data_lo);
    b = std::log10(data_hi);
    v = value > 0 ? std::log10(value) : -std::numeric_limits<double>::infinity();
  }
  if (b == a) return pixel_lo;
  return pixel_lo + (v - a) / (b - a) * (pixel_hi - pixel_lo);
}

namespace {

void data_range(const PlotSpec& spec, bool want_x, double* lo, double* hi) {
  *lo = std::numeric_limits<double>::infinity();
  *hi = -std::numeric_limits<double>::infinity();
  auto take = [&](double v) {
    if (!std::isfinite(v)) return;
    if ((want_x ? spec.log_x : spec.log_y) && v <= 0) return;
    *lo = std::min(*lo, v);
    *hi = std::max(*hi, v);
  };
  for (const Series& s : spec.series) {
    if (want_x) {
      for (double v : s.x) take(v);
    } else {
      for (double v : s.y) take(v);
      for (double v : s.y_lo) take(v);
      for (double v : s.y_hi) take(v);
    }
  }
  if (!std::isfinite(*lo)) {
    const bool log = want_x ? spec.log_x : spec.log_y;
    *lo = log ? 0.1 : 0.0;
    *hi = log ? 10.0 : 1.0;
  }
}

}  // namespace

PlotLayout layout_plot(const PlotSpec& spec, const PixelRect& panel, double font_px) {
  PlotLayout layout;
  layout.panel = panel;
  double x_lo, x_hi, y_lo, y_hi;
  data_range(spec, true, &x_lo, &x_hi);
  data_range(spec, false, &y_lo, &y_hi);
  if (spec.x_min) x_lo = *spec.x_min;
  if (spec.x_max) x_hi = *spec.x_max;
  if (spec.y_min) y_lo = *spec.y_min;
  if (spec.y_max) y_hi = *spec.y_max;
  if (spec.symmetric_y && !spec.log_y) {
    const double m = std::max(std::abs(y_lo), std::abs(y_hi));
    y_lo = -m;
    y_hi = m;
  }
  if (!(x_hi > x_lo)) x_hi = spec.log_x ? x_lo * 10.0 : x_lo + 1.0;
  if (!(y_hi > y_lo)) {
    if (spec.log_y) {
      y_lo /= 2;
      y_hi *= 2;
    } else {
      const double pad = std::max(std::abs(y_lo) * 0.1, 1e-3);
      y_lo -= pad;
      y_hi += pad;
    }
  }
  // The x axis runs exactly over the data (time); y is widened to whole ticks.
  if (spec.log_x) {
    layout.x_ticks = log_ticks(x_lo, x_hi);
    // log_ticks covers whole decades; the axis itself runs over the data only.
    layout.x_ticks.erase(
        std::remove_if(layout.x_ticks.begin(), layout.x_ticks.end(),
                       [&](double t) { return t < x_lo * (1 - 1e-9) || t > x_hi * (1 + 1e-9); }),
        layout.x_ticks.end());
  } else {
    layout.x_step = nice_tick_step(x_lo, x_hi, 8);
    layout.x_ticks = nice_ticks(x_lo, x_hi, 8);
  }
  if (spec.log_y) {
    y_lo = std::pow(10.0, std::floor(std::log10(y_lo)));
    y_hi = std::pow(10.0, std::ceil(std::log10(y_hi)));
    layout.y_ticks = log_ticks(y_lo, y_hi);
  } else {
    layout.y_step = nice_tick_step(y_lo, y_hi, 5);
    if (!spec.y_min) y_lo = std::floor(y_lo / layout.y_step + 1e-9) * layout.y_step;
    if (!spec.y_max) y_hi = std::ceil(y_hi / layout.y_step - 1e-9) * layout.y_step;
    layout.y_ticks = nice_ticks(y_lo, y_hi, 5);
  }
  const double left = font_px * 4.8;    // room for y tick labels and the y label
  const double bottom = font_px * 3.2;  // x tick labels and x label
  const double top = spec.title.empty() ? font_px * 0.8 : font_px * 2.2;
  const double right = font_px * 1.2;
  layout.data = {panel.x_px + left, panel.y_px + top, panel.width_px - left - right,
                 panel.height_px - top - bottom};
  layout.x = {x_lo, x_hi, layout.data.x_px, layout.data.right(), spec.log_x};
  layout.y = {y_lo, y_hi, layout.data.bottom(), layout.data.y_px, spec.log_y};
  return layout;
}

namespace {

bool drawable(double x, double y, const Axis& y_axis) {
  return std::isfinite(x) && std::isfinite(y) && !(y_axis.log && y <= 0);
}

// Thinned as pictures are drawn, or (thin false) every point as it is: the reference.
std::vector<PixelPoint> thinned(const std::vector<PixelPoint>& points, bool thin) {
  return thin ? thin_for_drawing(points) : points;
}

}  // namespace

std::vector<std::size_t> m4_indices(const double* x, const double* y, std::size_t n,
                                    const Axis& x_axis, const Axis& y_axis) {
  std::vector<std::size_t> kept;
  std::size_t i = 0;
  while (i < n) {
    if (!drawable(x[i], y[i], y_axis)) {
      if (kept.empty() || drawable(x[kept.back()], y[kept.back()], y_axis)) kept.push_back(i);
      ++i;
      continue;
    }
    const double column = std::floor(x_axis.to_pixel(x[i]));
    std::size_t lowest = i, highest = i, last = i;
    std::size_t j = i + 1;
    for (; j < n && drawable(x[j], y[j], y_axis) && std::floor(x_axis.to_pixel(x[j])) == column;
         ++j) {
      if (y[j] < y[lowest]) lowest = j;
      if (y[j] > y[highest]) highest = j;
      last = j;
    }
    std::size_t group[4] = {i, lowest, highest, last};
    std::sort(group, group + 4);
    for (std::size_t k = 0; k < 4; ++k) {
      if (k == 0 || group[k] != group[k - 1]) kept.push_back(group[k]);
    }
    i = j;
  }
  return kept;
}

namespace {

// The polyline through the points `indices` picks; a point the axes cannot show lifts the pen.
void path_polyline(cairo_t* cr, const Axis& ax, const Axis& ay, const double* x, const double* y,
                   const std::vector<std::size_t>& indices, bool thin) {
  std::vector<PixelPoint> run;
  for (std::size_t i : indices) {
    if (!drawable(x[i], y[i], ay)) {
      append_polyline(cr, thinned(run, thin));  // gaps where the value is undefined (NaN NEES)
      run.clear();
      continue;
    }
    run.push_back({ax.to_pixel(x[i]), ay.to_pixel(y[i])});
  }
  append_polyline(cr, thinned(run, thin));
}

// Every index of n, for a plot drawn undecimated.
std::vector<std::size_t> all_indices(std::size_t n) {
  std::vector<std::size_t> indices(n);
  for (std::size_t i = 0; i < n; ++i) indices[i] = i;
  return indices;
}

void draw_series(cairo_t* cr, const Series& s, const PlotLayout& layout, bool decimate) {
  auto pick = [&](const double* x, const double* y, std::size_t n) {
    return decimate ? m4_indices(x, y, n, layout.x, layout.y) : all_indices(n);
  };
  const Axis& ax = layout.x;
  const Axis& ay = layout.y;
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  switch (s.kind) {
    case Series::Kind::kBand: {
      // Fill contiguous finite runs between y_lo and y_hi; each edge decimated on its own.
      const std::size_t n = std::min({s.x.size(), s.y_lo.size(), s.y_hi.size()});
      // On a log axis the band is clamped to the bottom of the axis, not cut.
      std::vector<double> lo(n), hi(n);
      for (std::size_t k = 0; k < n; ++k) {
        lo[k] = ay.log ? std::max(s.y_lo[k], ay.data_lo) : s.y_lo[k];
        hi[k] = ay.log ? std::max(s.y_hi[k], ay.data_lo) : s.y_hi[k];
      }
      std::size_t i = 0;
      while (i < n) {
        while (i < n && !(std::isfinite(s.y_lo[i]) && std::isfinite(s.y_hi[i]))) ++i;
        std::size_t j = i;
        while (j < n && std::isfinite(s.y_lo[j]) && std::isfinite(s.y_hi[j])) ++j;
        if (j > i) {
          const double* x = s.x.data() + i;
          const std::vector<std::size_t> upper = pick(x, hi.data() + i, j - i);
          const std::vector<std::size_t> lower = pick(x, lo.data() + i, j - i);
          std::vector<PixelPoint> outline;
          for (std::size_t k : upper)
            outline.push_back({ax.to_pixel(x[k]), ay.to_pixel(hi[i + k])});
          std::vector<PixelPoint> bottom;
          for (std::size_t k : lower) bottom.push_back({ax.to_pixel(x[k]), ay.to_pixel(lo[i + k])});
          append_polyline(cr, thinned(outline, decimate));
          std::reverse(bottom.begin(), bottom.end());
          for (const PixelPoint& p : thinned(bottom, decimate)) cairo_line_to(cr, p.x_px, p.y_px);
          cairo_close_path(cr);
          set_colour(cr, s.colour, 0.16);
          cairo_fill(cr);
          set_colour(cr, s.colour, 0.55);
          cairo_set_line_width(cr, 0.8);
          path_polyline(cr, ax, ay, x, s.y_hi.data() + i, upper, decimate);
          path_polyline(cr, ax, ay, x, s.y_lo.data() + i, lower, decimate);
          cairo_stroke(cr);
        }
        i = j;
      }
      break;
    }
    case Series::Kind::kLine: {
      const std::size_t n = std::min(s.x.size(), s.y.size());
      path_polyline(cr, ax, ay, s.x.data(), s.y.data(), pick(s.x.data(), s.y.data(), n), decimate);
      set_colour(cr, s.colour);
      cairo_set_line_width(cr, s.line_width_px);
      if (!s.dash_px.empty()) {
        cairo_set_dash(cr, s.dash_px.data(), static_cast<int>(s.dash_px.size()), 0);
      } else if (s.dashed) {
        const double dashes[] = {6.0, 4.0};
        cairo_set_dash(cr, dashes, 2, 0);
      }
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
      break;
    }
    case Series::Kind::kPoints: {
      const std::size_t n = std::min(s.x.size(), s.y.size());
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        point_path(cr, s.point_shape, ax.to_pixel(s.x[i]), ay.to_pixel(s.y[i]), s.point_radius_px);
      }
      set_colour(cr, s.colour, 0.85);
      cairo_fill_preserve(cr);
      set_colour(cr, colours::kBackground);
      cairo_set_line_width(cr, 0.8);
      cairo_stroke(cr);
      break;
    }
  }
}

}  // namespace

void point_path(cairo_t* cr, PointShape shape, double x, double y, double r) {
  cairo_new_sub_path(cr);
  switch (shape) {
    case PointShape::kCircle:
      cairo_arc(cr, x, y, r, 0, 2 * M_PI);
      break;
    case PointShape::kSquare:
      cairo_rectangle(cr, x - 0.9 * r, y - 0.9 * r, 1.8 * r, 1.8 * r);
      break;
    case PointShape::kTriangle:
      cairo_move_to(cr, x, y - 1.2 * r);
      cairo_line_to(cr, x + 1.1 * r, y + 0.8 * r);
      cairo_line_to(cr, x - 1.1 * r, y + 0.8 * r);
      cairo_close_path(cr);
      break;
    case PointShape::kDiamond:
      cairo_move_to(cr, x, y - 1.25 * r);
      cairo_line_to(cr, x + 1.25 * r, y);
      cairo_line_to(cr, x, y + 1.25 * r);
      cairo_line_to(cr, x - 1.25 * r, y);
      cairo_close_path(cr);
      break;
  }
}

void draw_legend(cairo_t* cr, const std::vector<LegendEntry>& entries, double right_px,
                 double top_px, double font_px) {
  if (entries.empty()) return;
  double widest = 0;
  for (const LegendEntry& e : entries) widest = std::max(widest, text_width(cr, e.label, font_px));
  const double row = font_px * 1.45, symbol = font_px * 2.0, pad = font_px * 0.6;
  const double width = pad + symbol + pad * 0.7 + widest + pad;
  const double height = pad * 2 + row * static_cast<double>(entries.size()) - (row - font_px);
  const double left = right_px - width;
  cairo_rectangle(cr, left, top_px, width, height);
  set_colour(cr, colours::kBackground, 0.9);
  cairo_fill_preserve(cr);
  set_colour(cr, Rgba::hex(0xbdbdbd));
  cairo_set_line_width(cr, 0.8);
  cairo_stroke(cr);
  double y = top_px + pad + font_px * 0.5;
  for (const LegendEntry& e : entries) {
    const double x0 = left + pad, x1 = x0 + symbol, xm = 0.5 * (x0 + x1);
    switch (e.symbol) {
      case LegendEntry::Symbol::kLine:
      case LegendEntry::Symbol::kDashed:
      case LegendEntry::Symbol::kRay: {
        cairo_move_to(cr, x0, y);
        cairo_line_to(cr, x1, y);
        set_colour(cr, e.colour);
        cairo_set_line_width(cr, e.symbol == LegendEntry::Symbol::kRay ? 1.2 : 2.2);
        if (e.symbol == LegendEntry::Symbol::kDashed) {
          const double dashes[] = {5.0, 3.5};
          cairo_set_dash(cr, dashes, 2, 0);
        } else if (e.symbol == LegendEntry::Symbol::kLine && !e.dash.empty()) {
          cairo_set_dash(cr, e.dash.data(), static_cast<int>(e.dash.size()), 0);
        }
        cairo_stroke(cr);
        cairo_set_dash(cr, nullptr, 0, 0);
        break;
      }
      case LegendEntry::Symbol::kBand:
        cairo_rectangle(cr, x0, y - font_px * 0.4, symbol, font_px * 0.8);
        set_colour(cr, e.colour, 0.22);
        cairo_fill_preserve(cr);
        set_colour(cr, e.colour, 0.6);
        cairo_set_line_width(cr, 0.8);
        cairo_stroke(cr);
        break;
      case LegendEntry::Symbol::kPoint:
        point_path(cr, e.point_shape, xm, y, font_px * 0.3);
        set_colour(cr, e.colour);
        cairo_fill(cr);
        break;
      case LegendEntry::Symbol::kSquare:
        cairo_rectangle(cr, xm - font_px * 0.3, y - font_px * 0.3, font_px * 0.6, font_px * 0.6);
        set_colour(cr, e.colour);
        cairo_fill(cr);
        break;
      case LegendEntry::Symbol::kCircle:
        cairo_arc(cr, xm, y, font_px * 0.42, 0, 2 * M_PI);
        set_colour(cr, e.colour);
        cairo_set_line_width(cr, 1.6);
        cairo_stroke(cr);
        break;
      case LegendEntry::Symbol::kRing:  // small and thin: a tentative landmark
        cairo_arc(cr, xm, y, font_px * 0.2, 0, 2 * M_PI);
        set_colour(cr, e.colour);
        cairo_set_line_width(cr, 1.0);
        cairo_stroke(cr);
        break;
    }
    set_colour(cr, colours::kInk);
    draw_text(cr, e.label, x1 + pad * 0.7, y, font_px, Align::kLeft, VAlign::kMiddle);
    y += row;
  }
}

void draw_plot(cairo_t* cr, const PlotSpec& spec, const PlotLayout& layout, double font_px) {
  const PixelRect& d = layout.data;
  cairo_save(cr);
  // Grid.
  cairo_set_line_width(cr, 1.0);
  set_colour(cr, colours::kGrid);
  for (double t : layout.x_ticks) {
    const double px = std::round(layout.x.to_pixel(t)) + 0.5;
    cairo_move_to(cr, px, d.y_px);
    cairo_line_to(cr, px, d.bottom());
  }
  for (double t : layout.y_ticks) {
    const double py = std::round(layout.y.to_pixel(t)) + 0.5;
    cairo_move_to(cr, d.x_px, py);
    cairo_line_to(cr, d.right(), py);
  }
  cairo_stroke(cr);
  // Zero line on a linear y axis that spans 0 (errors are about 0).
  if (!spec.log_y && layout.y.data_lo < 0 && layout.y.data_hi > 0) {
    const double py = std::round(layout.y.to_pixel(0.0)) + 0.5;
    cairo_move_to(cr, d.x_px, py);
    cairo_line_to(cr, d.right(), py);
    set_colour(cr, Rgba::hex(0xa0a0a0));
    cairo_stroke(cr);
  }
  // Data, clipped to the frame.
  cairo_save(cr);
  cairo_rectangle(cr, d.x_px, d.y_px, d.width_px, d.height_px);
  cairo_clip(cr);
  for (const Series& s : spec.series) {
    if (s.kind == Series::Kind::kBand) draw_series(cr, s, layout, spec.decimate);
  }
  for (const Series& s : spec.series) {
    if (s.kind != Series::Kind::kBand) draw_series(cr, s, layout, spec.decimate);
  }
  cairo_restore(cr);
  // Frame and ticks.
  set_colour(cr, colours::kInk);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, std::round(d.x_px) + 0.5, std::round(d.y_px) + 0.5, std::round(d.width_px),
                  std::round(d.height_px));
  cairo_stroke(cr);
  const double tick = font_px * 0.35;
  for (double t : layout.x_ticks) {
    const double px = std::round(layout.x.to_pixel(t)) + 0.5;
    cairo_move_to(cr, px, d.bottom());
    cairo_line_to(cr, px, d.bottom() + tick);
    cairo_stroke(cr);
    draw_text(cr, (spec.log_x ? format_tick(t, t) : format_tick(t, layout.x_step)), px,
              d.bottom() + tick + 2, font_px * 0.86, Align::kCenter, VAlign::kTop);
  }
  for (double t : layout.y_ticks) {
    const double py = std::round(layout.y.to_pixel(t)) + 0.5;
    cairo_move_to(cr, d.x_px - tick, py);
    cairo_line_to(cr, d.x_px, py);
    cairo_stroke(cr);
    const std::string label = spec.log_y ? format_tick(t, t) : format_tick(t, layout.y_step);
    draw_text(cr, label, d.x_px - tick - 3, py, font_px * 0.86, Align::kRight, VAlign::kMiddle);
  }
  // Labels.
  draw_text(cr, spec.x_label, d.x_px + d.width_px / 2, layout.panel.bottom() - font_px * 0.35,
            font_px, Align::kCenter, VAlign::kBottom);
  cairo_save(cr);
  cairo_translate(cr, layout.panel.x_px + font_px * 0.3, d.y_px + d.height_px / 2);
  cairo_rotate(cr, -M_PI / 2);
  draw_text(cr, spec.y_label, 0, 0, font_px, Align::kCenter, VAlign::kTop);
  cairo_restore(cr);
  if (!spec.title.empty()) {
    draw_text(cr, spec.title, d.x_px, d.y_px - font_px * 0.6, font_px * 1.05, Align::kLeft,
              VAlign::kBottom, true);
  }
  if (!spec.note.empty()) {
    set_colour(cr, Rgba::hex(0x555555));
    draw_text(cr, spec.note, d.right(), d.y_px - font_px * 0.6, font_px * 0.85, Align::kRight,
              VAlign::kBottom);
  }
  // Legend.
  if (spec.legend) {
    std::vector<LegendEntry> entries;
    for (const Series& s : spec.series) {
      if (s.label.empty()) continue;
      LegendEntry e{s.label, s.colour, LegendEntry::Symbol::kLine};
      if (s.kind == Series::Kind::kBand) e.symbol = LegendEntry::Symbol::kBand;
      if (s.kind == Series::Kind::kPoints) e.symbol = LegendEntry::Symbol::kPoint;
      if (s.dashed && s.dash_px.empty()) e.symbol = LegendEntry::Symbol::kDashed;
      e.dash = s.dash_px;
      e.point_shape = s.point_shape;
      entries.push_back(e);
    }
    draw_legend(cr, entries, d.right() - 8, d.y_px + 8, font_px * 0.82);
  }
  cairo_restore(cr);
}

}  // namespace slamlab::render
