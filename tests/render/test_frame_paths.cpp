// A run's paths simplified once for all its frames: the prefix read off the whole run's
// simplification equals simplifying the prefix, frames drawn that way are the same pixels,
// and the work stays one pass over each path however many frames are drawn.

#include <gtest/gtest.h>

#include <cairo.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "render/draw_scene.hpp"
#include "render/fake_run.hpp"
#include "render/polyline.hpp"
#include "render/scene.hpp"

namespace slamlab::render {
namespace {

// A wandering path with straight stretches, turns, stops (repeated points) and reversals.
std::vector<PixelPoint> wandering_path(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<PixelPoint> points;
  double x = 100, y = 100, heading = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t r = rng() % 100;
    if (r < 5)
      heading += M_PI;  // doubling back
    else if (r < 30)
      heading += 0.3 * (static_cast<double>(rng() % 201) / 100.0 - 1.0);
    const double stride = r % 7 == 0 ? 0.0 : 0.05 + static_cast<double>(rng() % 100) / 200.0;
    x += stride * std::cos(heading);
    y += stride * std::sin(heading);
    points.push_back({x, y});
  }
  return points;
}

bool same(const std::vector<PixelPoint>& a, const std::vector<PixelPoint>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].x_px != b[i].x_px || a[i].y_px != b[i].y_px) return false;
  return true;
}

TEST(FramePaths, PrefixOfTheRunsSimplificationIsTheSimplificationOfThePrefix) {
  const std::vector<PixelPoint> path = wandering_path(1500, 3);
  PolylineSimplifier simplifier(kPolylineTolerancePx);
  for (const PixelPoint& p : path) simplifier.add(p);
  ASSERT_LT(simplifier.prefix(path.size()).size(), path.size() / 2);  // it does thin
  for (std::size_t n = 0; n <= path.size(); n += (n < 20 ? 1 : 37)) {
    const std::vector<PixelPoint> head(path.begin(), path.begin() + static_cast<long>(n));
    EXPECT_TRUE(same(simplifier.prefix(n), simplify_polyline(head, kPolylineTolerancePx)))
        << "prefix of " << n << " points";
  }
}

bool same_pixels(cairo_surface_t* a, cairo_surface_t* b) {
  cairo_surface_flush(a);
  cairo_surface_flush(b);
  const int h = cairo_image_surface_get_height(a), stride = cairo_image_surface_get_stride(a);
  return h == cairo_image_surface_get_height(b) && stride == cairo_image_surface_get_stride(b) &&
         std::memcmp(cairo_image_surface_get_data(a), cairo_image_surface_get_data(b),
                     static_cast<std::size_t>(h) * static_cast<std::size_t>(stride)) == 0;
}

TEST(FramePaths, FramesThroughOneThinnerAreTheSamePixelsAndOnePassOverEachPath) {
  fake::FakeRunOptions o;
  o.steps = 600;
  o.filters = {"ekf", "ukf"};
  const RunRecord record = fake::fake_run(o);
  const WorldBounds workspace = run_workspace(record);
  PathThinner thinner;
  std::size_t frames = 0;
  // Out of order and repeated, as the threads take them; both estimators, two sizes.
  for (int filter = 0; filter < 2; ++filter) {
    for (int step : {40, 10, 250, 599, 598, 300, 599, 0, 1, 2}) {
      const Scene scene = frame_scene(record, filter, step, SceneOptions{}, workspace);
      for (int width : {320, 200}) {
        SurfacePtr through = render_scene_image(scene, width, width * 9 / 16, &thinner);
        SurfacePtr alone = render_scene_image(scene, width, width * 9 / 16);
        EXPECT_TRUE(same_pixels(through.get(), alone.get()))
            << "filter " << filter << " step " << step << " width " << width;
        ++frames;
      }
    }
  }
  // Each path (the truth and each estimate, at each size) passed through once: 6 paths of
  // 600 points, where simplifying each frame's paths afresh would take about 20 times that.
  EXPECT_EQ(thinner.points_simplified(), 6u * 600u);
  EXPECT_EQ(frames, 40u);
}

TEST(FramePaths, WorkspaceGivenOnceIsTheWorkspaceOfTheRun) {
  const RunRecord record = fake::fake_run();
  const WorldBounds given = run_workspace(record);
  const Scene a = frame_scene(record, 0, 123, SceneOptions{}, given);
  const Scene b = frame_scene(record, 0, 123, SceneOptions{});
  EXPECT_EQ(a.workspace.min_x_m, b.workspace.min_x_m);
  EXPECT_EQ(a.workspace.max_x_m, b.workspace.max_x_m);
  EXPECT_EQ(a.workspace.min_y_m, b.workspace.min_y_m);
  EXPECT_EQ(a.workspace.max_y_m, b.workspace.max_y_m);
  EXPECT_EQ(a.source, &record);
  EXPECT_EQ(a.estimates.at(0).track_index, 0);
}

TEST(FramePaths, AnotherPathAtTheSameAddressStartsAgain) {
  // A thinner kept past its record (a later record at the same address) must not draw the
  // old path's points.
  fake::FakeRunOptions o;
  o.steps = 200;
  o.filters = {"ekf"};
  RunRecord record = fake::fake_run(o);
  const WorldBounds workspace = run_workspace(record);  // one view for both records
  PathThinner thinner;
  const Scene first = frame_scene(record, 0, 199, SceneOptions{}, workspace);
  SurfacePtr a = render_scene_image(first, 320, 180, &thinner);
  for (FilterTrack& track : record.filters)
    for (Pose2& mean : track.mean) mean.x() += 0.7;
  for (Pose2& pose : record.true_pose) pose.y() -= 0.4;
  const Scene second = frame_scene(record, 0, 150, SceneOptions{}, workspace);
  SurfacePtr through = render_scene_image(second, 320, 180, &thinner);
  SurfacePtr alone = render_scene_image(second, 320, 180);
  EXPECT_TRUE(same_pixels(through.get(), alone.get()));
  EXPECT_FALSE(same_pixels(a.get(), alone.get()));
  EXPECT_EQ(thinner.points_simplified(), 2u * 200u + 2u * 151u);
}

}  // namespace
}  // namespace slamlab::render
