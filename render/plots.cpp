#include "render/plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "metrics/chi_square.hpp"
#include "render/cairo_util.hpp"
#include "render/scene.hpp"

namespace slamlab::render {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double wrap_angle(double a) {
  a = std::remainder(a, 2 * M_PI);
  return a <= -M_PI ? a + 2 * M_PI : a;
}

std::string names_of(const RunRecord& record, const std::vector<int>& filters) {
  std::string names;
  for (int i : filters)
    names += (names.empty() ? "" : ", ") + record.filters[static_cast<std::size_t>(i)].name;
  return names;
}

// The NEES and NIS plots' series of estimator j. Overlaid (several estimators): markers of a
// shape per estimator every 1/24 of the run, so the lines read in black and white (a dash
// pattern would turn to noise on a line this jagged); the markers carry the legend entry.
void push_consistency_series(PlotSpec* spec, Series line, std::size_t j, bool overlaid) {
  if (!overlaid || line.x.empty()) {
    spec->series.push_back(std::move(line));
    return;
  }
  Series marks;
  marks.kind = Series::Kind::kPoints;
  marks.label = line.label;
  marks.colour = line.colour;
  marks.point_shape = series_point_shape(static_cast<int>(j));
  line.label.clear();
  const std::size_t n = line.x.size(), count = std::min<std::size_t>(n, 24);
  for (std::size_t i = 0; i < count; ++i) {
    // Staggered between estimators so the markers do not cover each other.
    const std::size_t k = std::min(n - 1, (2 * i + 1) * n / (2 * count) + j * n / (8 * count));
    if (!std::isfinite(line.y[k]) || line.y[k] <= 0) continue;
    marks.x.push_back(line.x[k]);
    marks.y.push_back(line.y[k]);
  }
  spec->series.push_back(std::move(line));
  spec->series.push_back(std::move(marks));
}

}  // namespace

PlotPage error_page(const RunRecord& record, const std::vector<int>& filters) {
  PlotPage page;
  page.title = display_title(record) + " \u2014 pose error of " + names_of(record, filters) +
               " with \u00b13\u03c3 envelope";
  const char* labels[3] = {"x error [m]", "y error [m]", "heading error [rad]"};
  const bool several = filters.size() > 1;
  for (int component = 0; component < 3; ++component) {
    PlotSpec spec;
    spec.x_label = "time [s]";
    spec.y_label = labels[component];
    spec.symmetric_y = true;
    spec.legend = component == 0;
    for (std::size_t j = 0; j < filters.size(); ++j) {
      const int index = filters[j];
      const FilterTrack& track = record.filters[static_cast<std::size_t>(index)];
      const Rgba colour = filter_colour(track.name, index);
      const int n =
          std::min<int>(steps_run(record, track), static_cast<int>(record.true_pose.size()));
      Series error, band, upper, lower;
      error.label = track.name + " error";
      error.colour = colour;
      error.line_width_px = 1.4;
      // The error lines stay solid (a dash pattern along a line that zigzags within each
      // pixel column turns to noise, and a PNG of 67000 steps to 830 KB): the estimators'
      // envelopes differ by dash length instead.
      band.kind = Series::Kind::kBand;
      band.label = several ? "" : "\u00b13\u03c3 (" + track.name + ")";
      band.colour = colour;
      upper.colour = lower.colour = colour;
      upper.dashed = lower.dashed = true;
      // Short dashes for the first estimator, long ones for the next (dots would turn to
      // noise on an envelope that moves within a pixel column, as the error lines do).
      upper.dash_px = lower.dash_px =
          j % 2 == 0 ? std::vector<double>{6.0, 4.0} : std::vector<double>{16.0, 5.0};
      upper.line_width_px = lower.line_width_px = 1.0;
      upper.label = several ? "\u00b13\u03c3 " + track.name : "";
      for (int k = 0; k < n; ++k) {
        const std::size_t i = static_cast<std::size_t>(k);
        const double t = record.t_s[i];
        double e = track.mean[i](component) - record.true_pose[i](component);
        if (component == 2) e = wrap_angle(e);
        const double var =
            i < track.pose_cov.size() ? track.pose_cov[i](component, component) : kNaN;
        const double s3 = var >= 0 ? 3 * std::sqrt(var) : kNaN;
        error.x.push_back(t);
        error.y.push_back(e);
        band.x.push_back(t);
        band.y_lo.push_back(-s3);
        band.y_hi.push_back(s3);
        upper.x.push_back(t);
        upper.y.push_back(s3);
        lower.x.push_back(t);
        lower.y.push_back(-s3);
      }
      // One filter: a shaded envelope; several: dashed envelopes in each filter's colour,
      // since overlapping shades would hide each other.
      if (several) {
        spec.series.push_back(upper);
        spec.series.push_back(lower);
      } else {
        spec.series.push_back(band);
      }
      spec.series.push_back(error);
    }
    if (record.t_s.size() > 0) {
      spec.x_min = record.t_s.front();
      spec.x_max = std::max(record.t_s.back(), record.t_s.front() + 1e-9);
    }
    page.panels.push_back(spec);
  }
  return page;
}

PlotPage nees_page(const RunRecord& record, const std::vector<int>& filters,
                   const std::vector<const FilterMetrics*>& metrics) {
  PlotPage page;
  page.title = display_title(record) + " \u2014 pose NEES of " + names_of(record, filters);
  PlotSpec spec;
  spec.x_label = "time [s]";
  spec.y_label = "NEES (3 dof)";
  spec.log_y = true;
  const ChiSquareBand band = chi_square_band(3, 1, 0.95);
  char note[96];
  std::snprintf(note, sizeof note, "95%% \u03c7\u00b2(3) band [%.3f, %.2f], log scale", band.lower,
                band.upper);
  spec.note = note;
  if (!record.t_s.empty()) {
    spec.x_min = record.t_s.front();
    spec.x_max = std::max(record.t_s.back(), record.t_s.front() + 1e-9);
  }
  Series shade;
  shade.kind = Series::Kind::kBand;
  shade.label = "95% \u03c7\u00b2 band";
  shade.colour = colours::kBand;
  if (!record.t_s.empty()) {
    shade.x = {record.t_s.front(), record.t_s.back()};
    shade.y_lo = {band.lower, band.lower};
    shade.y_hi = {band.upper, band.upper};
  }
  spec.series.push_back(shade);
  Series expected;
  expected.label = "expected value 3";
  expected.colour = Rgba::hex(0x757575);
  expected.dashed = true;
  expected.line_width_px = 1.0;
  expected.x = shade.x;
  expected.y = {3.0, 3.0};
  if (!expected.x.empty()) spec.series.push_back(expected);
  double lo = band.lower, hi = band.upper;
  for (std::size_t j = 0; j < filters.size(); ++j) {
    const int index = filters[j];
    const FilterTrack& track = record.filters[static_cast<std::size_t>(index)];
    const FilterMetrics* m = j < metrics.size() ? metrics[j] : nullptr;
    if (!m) continue;
    Series line;
    line.label = track.name + " NEES";
    line.colour = filter_colour(track.name, index);
    line.line_width_px = 1.3;
    for (std::size_t k = 0; k < m->nees.size() && k < record.t_s.size(); ++k) {
      line.x.push_back(record.t_s[k]);
      line.y.push_back(m->nees[k]);
      if (std::isfinite(m->nees[k]) && m->nees[k] > 0) {
        lo = std::min(lo, m->nees[k]);
        hi = std::max(hi, m->nees[k]);
      }
    }
    push_consistency_series(&spec, std::move(line), j, filters.size() > 1);
  }
  // Very small NEES values (a start at zero covariance) would squeeze the band: floor at 1e-3.
  spec.y_min = std::max(lo, 1e-3);
  spec.y_max = hi;
  page.panels.push_back(spec);
  return page;
}

// Updates further apart than this are not joined by the NIS line (MRCLAM's robots go
// 20-170 s without a sighting; a simulated sensor sees something every step).
constexpr double kNisGapS = 2.0;

bool has_nis(const RunRecord& record, const std::vector<int>& filters) {
  for (int i : filters)
    if (!record.filters[static_cast<std::size_t>(i)].nis.empty()) return true;
  return false;
}

PlotPage nis_page(const RunRecord& record, const std::vector<int>& filters) {
  PlotPage page;
  std::vector<int> with_nis;  // the title names only the estimators drawn
  for (int i : filters)
    if (has_nis(record, {i})) with_nis.push_back(i);
  page.title = display_title(record) + " \u2014 NIS / dof of " + names_of(record, with_nis);
  if (with_nis.empty()) return page;
  PlotSpec spec;
  spec.x_label = "time [s]";
  spec.y_label = "NIS / dof";
  spec.log_y = true;
  spec.note = "dof = 2 \u00d7 sightings, log scale";
  if (!record.t_s.empty()) {
    spec.x_min = record.t_s.front();
    spec.x_max = std::max(record.t_s.back(), record.t_s.front() + 1e-9);
  }
  // The band of each update step's dof, from the first filter with an innovation; the
  // quantiles are cached by dof (a run has few distinct sighting counts).
  std::vector<std::pair<int, ChiSquareBand>> bands;
  auto band_of = [&bands](int dof) {
    for (const auto& [d, b] : bands)
      if (d == dof) return b;
    const ChiSquareBand b = chi_square_band(dof, 1, 0.95);
    bands.emplace_back(dof, ChiSquareBand{b.lower / dof, b.upper / dof});
    return bands.back().second;
  };
  Series shade;
  shade.kind = Series::Kind::kBand;
  shade.colour = colours::kBand;
  for (int i : filters) {
    const FilterTrack& track = record.filters[static_cast<std::size_t>(i)];
    if (track.nis.empty()) continue;
    shade.label = filters.size() > 1 ? "95% \u03c7\u00b2 band (" + track.name + "'s dof)"
                                     : "95% \u03c7\u00b2 band";
    for (std::size_t k = 0; k < track.nis_dof.size() && k < record.t_s.size(); ++k) {
      if (track.nis_dof[k] <= 0) continue;
      const ChiSquareBand b = band_of(track.nis_dof[k]);
      shade.x.push_back(record.t_s[k]);
      shade.y_lo.push_back(b.lower);
      shade.y_hi.push_back(b.upper);
    }
    break;
  }
  double lo = 1.0, hi = 1.0;
  for (std::size_t k = 0; k < shade.x.size(); ++k) {
    lo = std::min(lo, shade.y_lo[k]);
    hi = std::max(hi, shade.y_hi[k]);
  }
  if (!shade.x.empty()) spec.series.push_back(shade);
  Series expected;
  expected.label = "expected value 1";
  expected.colour = Rgba::hex(0x757575);
  expected.dashed = true;
  expected.line_width_px = 1.0;
  if (!record.t_s.empty()) {
    expected.x = {record.t_s.front(), record.t_s.back()};
    expected.y = {1.0, 1.0};
    spec.series.push_back(expected);
  }
  for (std::size_t j = 0; j < filters.size(); ++j) {
    const int index = filters[j];
    const FilterTrack& track = record.filters[static_cast<std::size_t>(index)];
    if (track.nis.empty()) continue;
    Series line;
    line.label = track.name + " NIS / dof";
    line.colour = filter_colour(track.name, index);
    line.line_width_px = 1.3;
    for (std::size_t k = 0;
         k < track.nis.size() && k < track.nis_dof.size() && k < record.t_s.size(); ++k) {
      if (track.nis_dof[k] <= 0 || !std::isfinite(track.nis[k])) continue;
      const double v = track.nis[k] / track.nis_dof[k];
      // A blind stretch (no update for longer than kNisGapS) is a gap, not a line across it.
      if (!line.x.empty() && record.t_s[k] - line.x.back() > kNisGapS) {
        line.x.push_back(line.x.back());
        line.y.push_back(kNaN);
      }
      line.x.push_back(record.t_s[k]);
      line.y.push_back(v);
      if (v > 0) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    push_consistency_series(&spec, std::move(line), j, filters.size() > 1);
  }
  // A NIS of nearly 0 (a sighting exactly where predicted) would squeeze the band: floor.
  spec.y_min = std::max(lo, 1e-4);
  spec.y_max = hi;
  page.panels.push_back(spec);
  return page;
}

PlotPage landmark_page(const RunRecord& record, const std::vector<int>& filters,
                       const std::vector<const FilterMetrics*>& metrics) {
  PlotPage page;
  page.title =
      display_title(record) + " \u2014 final landmark error of " + names_of(record, filters);
  PlotSpec spec;
  spec.x_label = "time of first sight [s]";
  spec.y_label = "landmark error [m]";
  spec.y_min = 0.0;
  if (!record.t_s.empty()) {
    spec.x_min = record.t_s.front();
    spec.x_max = std::max(record.t_s.back(), record.t_s.front() + 1e-9);
  }
  for (std::size_t j = 0; j < filters.size(); ++j) {
    const int index = filters[j];
    const FilterTrack& track = record.filters[static_cast<std::size_t>(index)];
    const FilterMetrics* m = j < metrics.size() ? metrics[j] : nullptr;
    if (!m) continue;
    Series points;
    points.kind = Series::Kind::kPoints;
    points.label = track.name;
    points.colour = filter_colour(track.name, index);
    points.point_shape = series_point_shape(static_cast<int>(j));
    for (const LandmarkError& l : m->landmarks) {
      if (!l.mapped || l.first_seen_step < 0 ||
          static_cast<std::size_t>(l.first_seen_step) >= record.t_s.size())
        continue;
      points.x.push_back(record.t_s[static_cast<std::size_t>(l.first_seen_step)]);
      points.y.push_back(l.error_m);
    }
    spec.series.push_back(points);
  }
  page.panels.push_back(spec);
  return page;
}

void draw_page(cairo_t* cr, const PlotPage& page, double width, double height) {
  const double font_px = std::max(9.0, 15.0 * std::min(width / 1200.0, 1.3));
  set_colour(cr, colours::kBackground);
  cairo_paint(cr);
  set_colour(cr, colours::kInk);
  const double title_h = page.title.empty() ? 0.0 : font_px * 2.4;
  draw_text(cr, page.title, font_px, font_px * 0.8, font_px * 1.2, Align::kLeft, VAlign::kTop,
            true);
  const double panel_h =
      (height - title_h) / static_cast<double>(std::max<std::size_t>(1, page.panels.size()));
  for (std::size_t i = 0; i < page.panels.size(); ++i) {
    const PixelRect rect{0, title_h + panel_h * static_cast<double>(i), width, panel_h};
    set_colour(cr, colours::kInk);
    draw_plot(cr, page.panels[i], layout_plot(page.panels[i], rect, font_px), font_px);
  }
}

}  // namespace slamlab::render
