// Plots decimated per pixel column (M4): the points kept, the picture against the one drawn
// from every point, and the file sizes of plots of long runs.

#include <gtest/gtest.h>

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "render/cairo_util.hpp"
#include "render/fake_run.hpp"
#include "render/plot.hpp"
#include "render/plots.hpp"
#include "render/polyline.hpp"
#include "render/surfaces.hpp"
#include "support/sanitizers.hpp"

namespace slamlab::render {
namespace {

namespace fs = std::filesystem;

constexpr std::uintmax_t kMaxPlotBytes = 500 * 1024;

RunRecord long_run(int steps, const std::vector<std::string>& filters) {
  fake::FakeRunOptions o;
  o.steps = steps;
  o.problem = Problem::kLocalization;
  o.filters = filters;
  o.sensor_range_m = 0.5;  // few sightings: the plots do not draw them
  return fake::fake_run(o);
}

// Gives each track a deterministic NIS: one or two sightings at two of every three steps
// (dof 2 or 4, so the band changes from step to step), none at the third, values spread
// over three decades. With one_sighting: dof 2 at one step in 30 only, as on MRCLAM
// (robot 2: 1 977 update steps of 66 975).
RunRecord with_nis(RunRecord record, bool one_sighting = false) {
  for (FilterTrack& track : record.filters) {
    const std::size_t n = track.mean.size();
    track.nis.assign(n, std::numeric_limits<double>::quiet_NaN());
    track.nis_dof.assign(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
      if (one_sighting ? k % 30 != 0 : k % 3 == 2) continue;
      track.nis_dof[k] = k % 3 == 0 || one_sighting ? 2 : 4;
      track.nis[k] =
          track.nis_dof[k] * std::pow(10.0, 1.5 * std::sin(0.37 * static_cast<double>(k)));
    }
  }
  return record;
}

// Turns decimation off in every panel: the reference drawn from every point.
PlotPage undecimated(PlotPage page) {
  for (PlotSpec& spec : page.panels) spec.decimate = false;
  return page;
}

SurfacePtr raster(const PlotPage& page, int width_px, int height_px) {
  SurfacePtr image = make_image_surface(width_px, height_px);
  ContextPtr cr = make_context(image.get());
  draw_page(cr.get(), page, width_px, height_px);
  cairo_surface_flush(image.get());
  return image;
}

struct RasterDifference {
  double share_over_threshold = 0.0;  // of all pixels, any channel off by more than threshold
  int largest = 0;                    // largest channel difference anywhere
  double mean = 0.0;                  // mean channel difference
};

// Channel c of pixel (x, y), averaged over the (2 r + 1)^2 pixels around it (r = 0: itself).
double channel(cairo_surface_t* image, int x, int y, int c, int r) {
  const int w = cairo_image_surface_get_width(image), h = cairo_image_surface_get_height(image);
  const int stride = cairo_image_surface_get_stride(image);
  const unsigned char* p = cairo_image_surface_get_data(image);
  double sum = 0.0;
  int count = 0;
  for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy) {
    for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
      sum += p[static_cast<std::size_t>(yy) * static_cast<std::size_t>(stride) +
               4 * static_cast<std::size_t>(xx) + static_cast<std::size_t>(c)];
      ++count;
    }
  }
  return sum / count;
}

// Differences of a and b pixel by pixel; blur_radius > 0 compares box-blurred images, as an
// eye a pixel's width away sees them.
RasterDifference compare(cairo_surface_t* a, cairo_surface_t* b, int threshold,
                         int blur_radius = 0) {
  const int w = cairo_image_surface_get_width(a), h = cairo_image_surface_get_height(a);
  RasterDifference d;
  long over = 0;
  double sum = 0.0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int worst = 0;
      for (int c = 0; c < 3; ++c) {
        const double diff =
            std::abs(channel(a, x, y, c, blur_radius) - channel(b, x, y, c, blur_radius));
        sum += diff;
        worst = std::max(worst, static_cast<int>(std::lround(diff)));
      }
      d.largest = std::max(d.largest, worst);
      if (worst > threshold) ++over;
    }
  }
  d.share_over_threshold = static_cast<double>(over) / (static_cast<double>(w) * h);
  d.mean = sum / (3.0 * w * h);
  return d;
}

std::uintmax_t file_size_of(const DrawFunction& draw, const std::string& kind, int w, int h) {
  const fs::path path =
      fs::temp_directory_path() / ("slamlab_plot_size_" + std::to_string(::getpid()) + "." + kind);
  std::string error;
  const bool ok = kind == "png"   ? save_png(draw, w, h, path.string(), &error)
                  : kind == "svg" ? save_svg(draw, w, h, path.string(), &error)
                                  : save_pdf(draw, w, h, path.string(), &error);
  EXPECT_TRUE(ok) << error;
  const std::uintmax_t size = fs::file_size(path);
  fs::remove(path);
  return size;
}

TEST(PlotDecimation, KeepsFirstLastLowestAndHighestOfEveryPixelColumn) {
  const Axis x_axis{0.0, 1000.0, 100.0, 600.0, false};  // 500 columns
  const Axis y_axis{-2.0, 2.0, 400.0, 0.0, false};
  const std::size_t n = 100000;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 1000.0 * static_cast<double>(i) / (n - 1);
    y[i] =
        std::sin(0.37 * static_cast<double>(i)) + 0.5 * std::sin(0.0011 * static_cast<double>(i));
  }
  y[5000] = std::numeric_limits<double>::quiet_NaN();  // a gap
  const std::vector<std::size_t> kept = m4_indices(x.data(), y.data(), n, x_axis, y_axis);
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  EXPECT_LE(kept.size(), 4u * 501u + 2u);
  EXPECT_NE(std::find(kept.begin(), kept.end(), 5000u), kept.end()) << "the gap is kept";
  // Per column (between gaps), the kept points span the same y range and start and end at
  // the same points as all points of the column.
  std::size_t i = 0;
  while (i < n) {
    if (!std::isfinite(y[i])) {
      ++i;
      continue;
    }
    const double column = std::floor(x_axis.to_pixel(x[i]));
    std::size_t j = i;
    double lo = y[i], hi = y[i];
    while (j < n && std::isfinite(y[j]) && std::floor(x_axis.to_pixel(x[j])) == column) {
      lo = std::min(lo, y[j]);
      hi = std::max(hi, y[j]);
      ++j;
    }
    double kept_lo = std::numeric_limits<double>::infinity(), kept_hi = -kept_lo;
    std::vector<std::size_t> in_column;
    for (std::size_t k : kept) {
      if (k >= i && k < j) in_column.push_back(k);
    }
    ASSERT_FALSE(in_column.empty()) << "column " << column;
    for (std::size_t k : in_column) {
      kept_lo = std::min(kept_lo, y[k]);
      kept_hi = std::max(kept_hi, y[k]);
    }
    EXPECT_EQ(in_column.front(), i);
    EXPECT_EQ(in_column.back(), j - 1);
    EXPECT_EQ(kept_lo, lo);
    EXPECT_EQ(kept_hi, hi);
    EXPECT_LE(in_column.size(), 4u);
    i = j;
  }
}

double distance_to_polyline(const PixelPoint& p, const std::vector<PixelPoint>& line) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const double dx = line[i + 1].x_px - line[i].x_px, dy = line[i + 1].y_px - line[i].y_px;
    const double length2 = dx * dx + dy * dy;
    const double t =
        length2 > 0
            ? std::clamp(((p.x_px - line[i].x_px) * dx + (p.y_px - line[i].y_px) * dy) / length2,
                         0.0, 1.0)
            : 0.0;
    best =
        std::min(best, std::hypot(p.x_px - line[i].x_px - t * dx, p.y_px - line[i].y_px - t * dy));
  }
  return best;
}

TEST(PolylineThinning, EveryPointStaysWithinTheToleranceAndFewRemain) {
  // A slow wandering path sampled far finer than a pixel, with sub-pixel jitter and a
  // turn back on itself: what a robot's trajectory looks like at 67 Hz.
  std::vector<PixelPoint> path;
  for (int i = 0; i < 20000; ++i) {
    const double s = 0.01 * i;
    path.push_back({200 + 80 * std::sin(0.02 * s) * std::cos(0.013 * s) + 0.02 * std::sin(7.0 * i),
                    150 + 60 * std::sin(0.031 * s) + 0.02 * std::cos(5.0 * i)});
  }
  const double tolerance = kPolylineTolerancePx;
  const std::vector<PixelPoint> kept = simplify_polyline(path, tolerance);
  EXPECT_LT(kept.size(), path.size() / 10);
  EXPECT_EQ(kept.front().x_px, path.front().x_px);
  EXPECT_EQ(kept.back().y_px, path.back().y_px);
  for (std::size_t i = 0; i < path.size(); i += 7)
    ASSERT_LE(distance_to_polyline(path[i], kept), tolerance * 1.0001) << "point " << i;
  // A zigzag of a pixel keeps its corners.
  std::vector<PixelPoint> zigzag;
  for (int i = 0; i < 50; ++i) zigzag.push_back({static_cast<double>(i), i % 2 ? 1.0 : 0.0});
  EXPECT_EQ(simplify_polyline(zigzag, tolerance).size(), zigzag.size());
}

// The error and NEES plots of a 67,000-step run, decimated and drawn from every point, in
// the size the report uses. The fake run's errors swing through their whole range every
// two pixel columns, the hardest case: there the antialiased coverage of a dense column is
// a little lighter decimated (Cairo's strokes are 1.4 px wide, M4 is exact for 1 px). The
// mean channel difference stays under 3 of 255; seen at arm's length (3x3 box blur) no
// pixel differs by more than 96 and fewer than 6 % by more than 24.
TEST(PlotDecimation, LooksLikeThePlotOfEveryPoint) {
  // The NIS as sparse as on MRCLAM (the dense NIS, with a band that changes its dof at
  // every step, is drawn in PlotFileSize: undecimated it takes Cairo ten times longer).
  const RunRecord record = with_nis(long_run(67000, {"ekf"}), true);
  const std::vector<FilterMetrics> metrics = fake::fake_metrics(record);
  const std::vector<const FilterMetrics*> m = {&metrics[0]};
  struct Case {
    PlotPage page;
    int height_px;
  };
  for (const Case& c : {Case{error_page(record, {0}), 900}, Case{nees_page(record, {0}, m), 520},
                        Case{nis_page(record, {0}), 520}}) {
    SCOPED_TRACE(c.page.title);
    SurfacePtr decimated = raster(c.page, 1200, c.height_px);
    SurfacePtr full = raster(undecimated(c.page), 1200, c.height_px);
    const RasterDifference d = compare(decimated.get(), full.get(), 24);
    const RasterDifference blurred = compare(decimated.get(), full.get(), 24, 1);
    EXPECT_LT(d.mean, 3.0);
    EXPECT_LT(blurred.share_over_threshold, 0.06);
    EXPECT_LE(blurred.largest, 96);
  }
}

// The NIS plot's data: each update step's NIS over its dof, the band of that dof
// (chi-square quantiles written out for 2 and 4 dof), nothing at a step without sightings,
// and no panel for estimators without an innovation.
TEST(NisPlot, DrawsNisPerDofInsideTheBandOfEachStepsDof) {
  RunRecord record = with_nis(long_run(30, {"ekf", "pf"}));
  record.filters[1].nis.clear();  // the pf: no innovation
  record.filters[1].nis_dof.clear();
  EXPECT_TRUE(nis_page(record, {1}).panels.empty());
  EXPECT_FALSE(has_nis(record, {1}));
  EXPECT_TRUE(has_nis(record, {0, 1}));
  const PlotPage page = nis_page(record, {0});
  ASSERT_EQ(page.panels.size(), 1u);
  const PlotSpec& spec = page.panels[0];
  EXPECT_TRUE(spec.log_y);
  const Series* band = nullptr;
  const Series* line = nullptr;
  for (const Series& s : spec.series) {
    if (s.kind == Series::Kind::kBand) band = &s;
    if (s.label == "ekf NIS / dof") line = &s;
  }
  ASSERT_TRUE(band && line);
  ASSERT_EQ(line->x.size(), 20u);  // two of every three of the 30 steps
  ASSERT_EQ(band->x.size(), 20u);
  // chi2 quantiles 0.025 / 0.975: 2 dof 0.0506356 / 7.377759; 4 dof 0.4844186 / 11.143287.
  const FilterTrack& t = record.filters[0];
  std::size_t i = 0;
  for (std::size_t k = 0; k < t.nis.size(); ++k) {
    if (t.nis_dof[k] == 0) continue;
    EXPECT_EQ(line->x[i], record.t_s[k]);
    EXPECT_DOUBLE_EQ(line->y[i], t.nis[k] / t.nis_dof[k]);
    const bool two = t.nis_dof[k] == 2;
    EXPECT_NEAR(band->y_lo[i], two ? 0.0506356 / 2 : 0.4844186 / 4, 1e-6);
    EXPECT_NEAR(band->y_hi[i], two ? 7.377759 / 2 : 11.143287 / 4, 1e-6);
    ++i;
  }
  // A blind stretch of 10 s from step 15 on: the line breaks there (one NaN), once.
  for (std::size_t k = 15; k < record.t_s.size(); ++k) record.t_s[k] += 10.0;
  const PlotPage gapped = nis_page(record, {0});
  for (const Series& s : gapped.panels[0].series) {
    if (s.label != "ekf NIS / dof") continue;
    EXPECT_EQ(s.x.size(), 21u);
    EXPECT_EQ(std::count_if(s.y.begin(), s.y.end(), [](double v) { return std::isnan(v); }), 1);
  }
}

TEST(PlotDecimation, DecimationMatters) {
  // The comparison above would pass for a plot that draws nothing: the undecimated
  // reference differs from an empty plot.
  const RunRecord record = long_run(67000, {"ekf"});
  PlotPage page = error_page(record, {0});
  PlotPage empty = page;
  for (PlotSpec& spec : empty.panels) {
    for (Series& s : spec.series) {
      s.y.assign(s.y.size(), std::numeric_limits<double>::quiet_NaN());
      s.y_lo = s.y_hi = s.y;
    }
  }
  SurfacePtr full = raster(undecimated(page), 1200, 900);
  SurfacePtr nothing = raster(empty, 1200, 900);
  const RasterDifference d = compare(full.get(), nothing.get(), 24);
  EXPECT_GT(d.mean, 10.0);
  EXPECT_GT(d.share_over_threshold, 0.2);
}

// The fake run with its covariance varying over the run as it does over 67,000 steps (a
// filter's covariance follows the sightings, not the step rate); the errors still swing
// through their range every 125 steps, so every pixel column of the error lines keeps its
// four points.
RunRecord long_run_slow_covariance(int steps, const std::vector<std::string>& filters) {
  RunRecord record = long_run(steps, filters);
  const double scale = 67000.0 / steps;
  for (FilterTrack& track : record.filters) {
    for (std::size_t k = 0; k < track.pose_cov.size(); ++k) {
      const double s = scale * static_cast<double>(k);
      const double sx = 0.03 + 0.05 * (1 + std::sin(0.01 * s)),
                   sy = 0.03 + 0.04 * (1 + std::cos(0.013 * s));
      Eigen::Matrix3d& P = track.pose_cov[k];
      P(0, 0) = sx * sx;
      P(1, 1) = sy * sy;
      P(0, 1) = P(1, 0) = 0.3 * sx * sy;
    }
  }
  return record;
}

// No plot file over 500 KB, however many steps: the pictures cost their pixels.
class PlotFileSize : public ::testing::TestWithParam<int> {};

TEST_P(PlotFileSize, StaysUnder500KB) {
  if (GetParam() > 100000) SLAMLAB_NORMAL_BUILD_ONLY("the shorter runs draw the same plots");
  const RunRecord record = with_nis(long_run_slow_covariance(GetParam(), {"ekf", "ukf"}));
  const std::vector<FilterMetrics> metrics = fake::fake_metrics(record);
  const std::vector<const FilterMetrics*> both = {&metrics[0], &metrics[1]};
  struct Case {
    PlotPage page;
    int height_px;
  };
  for (const Case& c : {Case{error_page(record, {0}), 900}, Case{error_page(record, {0, 1}), 900},
                        Case{nees_page(record, {0}, {&metrics[0]}), 520},
                        Case{nees_page(record, {0, 1}, both), 520},
                        Case{nis_page(record, {0, 1}), 520}}) {  // its band and both lines
    const DrawFunction draw = [&c](cairo_t* cr, double w, double h) {
      draw_page(cr, c.page, w, h);
    };
    for (const std::string kind : {"png", "svg", "pdf"}) {
      EXPECT_LE(file_size_of(draw, kind, 1200, c.height_px), kMaxPlotBytes)
          << c.page.title << " as " << kind << ", " << GetParam() << " steps";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Steps, PlotFileSize, ::testing::Values(67000, 1000000));

}  // namespace
}  // namespace slamlab::render
