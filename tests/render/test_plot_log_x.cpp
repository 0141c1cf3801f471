// A logarithmic x axis: equal ratios take equal widths, ticks are decades inside the data.
#include <gtest/gtest.h>

#include <cmath>

#include "render/plot.hpp"

namespace {

using namespace slamlab::render;

TEST(PlotLogX, EqualRatiosTakeEqualWidthsAndTicksStayInsideTheData) {
  PlotSpec spec;
  Series s;
  s.x = {0.001, 0.01, 0.1, 1.0};
  s.y = {1, 2, 3, 4};
  spec.series.push_back(s);
  spec.log_x = true;
  const PlotLayout layout = layout_plot(spec, {0, 0, 800, 400});
  EXPECT_TRUE(layout.x.log);
  const double a = layout.x.to_pixel(0.001), b = layout.x.to_pixel(0.01),
               c = layout.x.to_pixel(0.1), d = layout.x.to_pixel(1.0);
  EXPECT_NEAR(b - a, c - b, 1e-9);
  EXPECT_NEAR(c - b, d - c, 1e-9);
  EXPECT_NEAR(a, layout.data.x_px, 1e-9);
  EXPECT_NEAR(d, layout.data.right(), 1e-9);
  ASSERT_FALSE(layout.x_ticks.empty());
  for (double t : layout.x_ticks) {
    EXPECT_GE(t, 0.001 * (1 - 1e-9));
    EXPECT_LE(t, 1.0 * (1 + 1e-9));
  }
  // A linear axis over the same data puts 0.001 and 0.01 almost on one pixel.
  spec.log_x = false;
  const PlotLayout linear = layout_plot(spec, {0, 0, 800, 400});
  EXPECT_LT(linear.x.to_pixel(0.01) - linear.x.to_pixel(0.001), 0.02 * (d - a));
}

TEST(PlotLogX, NonPositiveValuesDoNotWidenTheAxis) {
  PlotSpec spec;
  Series s;
  s.x = {0.0, 0.1, 10.0};
  s.y = {1, 2, 3};
  spec.series.push_back(s);
  spec.log_x = true;
  const PlotLayout layout = layout_plot(spec, {0, 0, 800, 400});
  EXPECT_DOUBLE_EQ(layout.x.data_lo, 0.1);
  EXPECT_DOUBLE_EQ(layout.x.data_hi, 10.0);
}

}  // namespace
