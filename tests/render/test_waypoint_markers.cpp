// Waypoint markers thinned to what their pixels show (separated_markers): every marker left
// out lies within the distance of one kept, the kept ones are that far apart, and a figure
// of 100,000 waypoints costs the markers its pixels hold, not one per waypoint.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "render/draw_scene.hpp"
#include "render/fake_run.hpp"
#include "render/polyline.hpp"
#include "render/scene.hpp"
#include "render/surfaces.hpp"

namespace slamlab::render {
namespace {

double distance(const PixelPoint& a, const PixelPoint& b) {
  return std::hypot(a.x_px - b.x_px, a.y_px - b.y_px);
}

TEST(SeparatedMarkers, KeepsMarkersApartAndCoversEveryOneLeftOut) {
  std::mt19937_64 rng(11);
  // Uniform in [0, 60) px from the generator's bits (our own distribution, same on every
  // platform), with a cluster of exact duplicates.
  const auto coordinate = [&rng] { return 60.0 * static_cast<double>(rng() >> 11) * 0x1p-53; };
  std::vector<PixelPoint> centres;
  for (int i = 0; i < 2000; ++i) centres.push_back({coordinate(), coordinate()});
  for (int i = 0; i < 50; ++i) centres.push_back(centres[7]);
  const double d = 3.5;
  const std::vector<std::size_t> kept = separated_markers(centres, d);
  ASSERT_FALSE(kept.empty());
  EXPECT_EQ(kept.front(), 0u);  // the first marker is always drawn
  std::vector<bool> is_kept(centres.size(), false);
  for (std::size_t n = 0; n < kept.size(); ++n) {
    if (n > 0) {
      EXPECT_LT(kept[n - 1], kept[n]);  // in the order given
    }
    is_kept[kept[n]] = true;
  }
  for (std::size_t a = 0; a < kept.size(); ++a) {
    for (std::size_t b = a + 1; b < kept.size(); ++b) {
      ASSERT_GE(distance(centres[kept[a]], centres[kept[b]]), d) << kept[a] << " " << kept[b];
    }
  }
  for (std::size_t i = 0; i < centres.size(); ++i) {
    if (is_kept[i]) continue;
    bool covered = false;
    for (const std::size_t k : kept) covered = covered || distance(centres[i], centres[k]) < d;
    ASSERT_TRUE(covered) << "marker " << i << " left out with no kept marker near it";
  }
  // 2050 markers on a 60 x 60 px square hold far fewer separated ones.
  EXPECT_LT(kept.size(), 600u);
}

TEST(SeparatedMarkers, KeepsEveryMarkerOfASparsePathAndSkipsNonFinite) {
  std::vector<PixelPoint> centres = {{0, 0}, {10, 0}, {10, 10}, {0, 10}, {0, 3.6}};
  EXPECT_EQ(separated_markers(centres, 3.5), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  centres.push_back({std::nan(""), 1.0});
  centres.push_back({0.0, 0.1});  // under the first
  EXPECT_EQ(separated_markers(centres, 3.5), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  // Far outside the canvas: kept without overflowing the grid.
  centres = {{-1e300, 1e300}, {1e300, -1e300}};
  EXPECT_EQ(separated_markers(centres, 3.5).size(), 2u);
}

TEST(SeparatedMarkers, AFigureOf100000WaypointsHoldsTheMarkersItsPixelsShow) {
  RunRecord record =
      fake::fake_run(fake::FakeRunOptions{200, Problem::kLocalization, {"ekf"}, 4.0});
  const std::string sparse = svg_string(
      [&](cairo_t* cr, double w, double h) {
        const Scene scene = final_scene(record, {0}, SceneOptions{});
        const FrameLayout layout = frame_layout(w, h);
        draw_scene(cr, scene, layout, frame_view(scene, layout), nullptr);
      },
      1280, 720);
  // 100,000 waypoints round a circle of radius 3 m within the run's workspace.
  std::vector<Eigen::Vector2d> dense;
  for (int i = 0; i < 100'000; ++i) {
    const double a = 2 * M_PI * i / 100'000.0;
    dense.emplace_back(3.0 + 3.0 * std::cos(a), 3.0 + 3.0 * std::sin(a));
  }
  record.waypoints_m = dense;
  const Scene scene = final_scene(record, {0}, SceneOptions{});
  const FrameLayout layout = frame_layout(1280, 720);
  const WorldToPixel view = frame_view(scene, layout);
  std::vector<PixelPoint> centres;
  for (const Eigen::Vector2d& w : dense) centres.push_back({view(w).x(), view(w).y()});
  const std::size_t kept = separated_markers(centres, 3.5).size();
  const double circumference_px = 2 * M_PI * 3.0 * view.scale_px_per_m;
  // Along the circle, one marker per radius of arc at most (and at least half that).
  EXPECT_LE(static_cast<double>(kept), circumference_px / 3.5 + 2);
  EXPECT_GE(static_cast<double>(kept), 0.5 * circumference_px / 3.5);
  const std::string svg = svg_string(
      [&](cairo_t* cr, double w, double h) {
        const FrameLayout l = frame_layout(w, h);
        draw_scene(cr, scene, l, frame_view(scene, l), nullptr);
      },
      1280, 720);
  // A marker is a few hundred bytes of SVG: 100,000 of them were tens of MB.
  EXPECT_LT(svg.size(), sparse.size() + 400 * kept + 200'000) << svg.size();
}

}  // namespace
}  // namespace slamlab::render
