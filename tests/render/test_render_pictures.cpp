// Renderer tests on small fixed scenes: colours at known pixels, ellipse axes in pixels,
// determinism, a committed reference image, plot ticks and data-to-pixel mapping.

#include <gtest/gtest.h>

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "render/draw_scene.hpp"
#include "render/fake_run.hpp"
#include "render/plot.hpp"
#include "render/png_writer.hpp"
#include "render/scene.hpp"
#include "render/surfaces.hpp"

namespace slamlab::render {
namespace {

struct Pixel {
  int r, g, b;
};

Pixel pixel_at(cairo_surface_t* image, double x, double y) {
  cairo_surface_flush(image);
  const int xi = static_cast<int>(std::floor(x)), yi = static_cast<int>(std::floor(y));
  if (xi < 0 || yi < 0 || xi >= cairo_image_surface_get_width(image) ||
      yi >= cairo_image_surface_get_height(image)) {
    return {-1, -1, -1};
  }
  const unsigned char* data = cairo_image_surface_get_data(image);
  const int stride = cairo_image_surface_get_stride(image);
  const auto word = *reinterpret_cast<const std::uint32_t*>(data + yi * stride + 4 * xi);
  return {static_cast<int>((word >> 16) & 255), static_cast<int>((word >> 8) & 255),
          static_cast<int>(word & 255)};
}

bool near(const Pixel& p, const Rgba& c, int tolerance = 3) {
  return std::abs(p.r - static_cast<int>(std::lround(c.r * 255))) <= tolerance &&
         std::abs(p.g - static_cast<int>(std::lround(c.g * 255))) <= tolerance &&
         std::abs(p.b - static_cast<int>(std::lround(c.b * 255))) <= tolerance;
}

RunRecord small_localization_run() {
  fake::FakeRunOptions o;
  o.steps = 120;
  o.problem = Problem::kLocalization;
  o.filters = {"ekf"};
  return fake::fake_run(o);
}

TEST(RenderScene, PixelOfAKnownLandmarkHasTheLandmarkColour) {
  const RunRecord record = small_localization_run();
  const Scene scene = frame_scene(record, 0, 10, SceneOptions{});
  const FrameLayout layout = frame_layout(1280, 720);
  const WorldToPixel view = frame_view(scene, layout);
  SurfacePtr image = render_scene_image(scene, 1280, 720);
  for (const Landmark& l : record.true_landmarks) {
    const Eigen::Vector2d q = view({l.x_m, l.y_m});
    EXPECT_TRUE(near(pixel_at(image.get(), q.x(), q.y()), colours::kLandmark))
        << "landmark " << l.id;
  }
  // And a point of empty workspace far from everything is background.
  const Eigen::Vector2d empty = view({3.0, 3.0});
  EXPECT_TRUE(
      near(pixel_at(image.get(), empty.x() + 0.5, empty.y() + 0.5), colours::kBackground, 20));
}

TEST(RenderScene, CovarianceEllipseMathsHasSigmaScaledAxesAndAngle) {
  // A covariance with principal axes along 45 degrees, standard deviations 0.4 and 0.1.
  const double c = std::cos(M_PI / 4), s = std::sin(M_PI / 4);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  const Eigen::Matrix2d cov = R * Eigen::Vector2d(0.16, 0.01).asDiagonal() * R.transpose();
  const Ellipse e = covariance_ellipse({1, 2}, cov, 3.0, 2.0);
  EXPECT_NEAR(e.semi_major_m, 3.0 * 2.0 * 0.4, 1e-12);
  EXPECT_NEAR(e.semi_minor_m, 3.0 * 2.0 * 0.1, 1e-12);
  EXPECT_NEAR(std::abs(std::remainder(e.angle_rad - M_PI / 4, M_PI)), 0.0, 1e-9);
}

// The drawn pose ellipse of a known covariance measured in pixels along its axes.
TEST(RenderScene, DrawnEllipseHasTheRightAxesInPixels) {
  Scene scene;
  scene.has_truth = false;
  scene.show_rays = false;
  scene.workspace.include({-5, -5});
  scene.workspace.include({5, 5});
  SceneEstimate estimate;
  estimate.filter = "ekf";
  estimate.colour = filter_colour("ekf", 0);
  const Eigen::Matrix2d cov =
      Eigen::Vector2d(0.5 * 0.5, 0.2 * 0.2).asDiagonal();  // std 0.5 m, 0.2 m
  estimate.pose_ellipse = covariance_ellipse({0, 0}, cov, 3.0);
  estimate.has_pose_ellipse = true;
  scene.estimates.push_back(estimate);
  const FrameLayout layout = frame_layout(1280, 720);
  const WorldToPixel view = frame_view(scene, layout);
  SurfacePtr image = render_scene_image(scene, 1280, 720);
  const Eigen::Vector2d center = view({0, 0});
  // Walk outward from the centre; the stroke is the last pixel that is clearly blue.
  auto radius_along = [&](double dx, double dy) {
    double last = -1;
    for (int i = 1; i < 400; ++i) {
      const Pixel p = pixel_at(image.get(), center.x() + dx * i, center.y() + dy * i);
      if (p.b - p.r > 80) last = i;
    }
    return last;
  };
  const double expected_major_px = 1.5 * view.scale_px_per_m;  // 3 sigma of 0.5 m
  const double expected_minor_px = 0.6 * view.scale_px_per_m;  // 3 sigma of 0.2 m
  EXPECT_NEAR(radius_along(1, 0), expected_major_px, 1.5);
  EXPECT_NEAR(radius_along(-1, 0), expected_major_px, 1.5);
  EXPECT_NEAR(radius_along(0, 1), expected_minor_px, 1.5);
  EXPECT_NEAR(radius_along(0, -1), expected_minor_px, 1.5);
}

TEST(RenderScene, IdenticalInputGivesIdenticalBytes) {
  const RunRecord record = fake::fake_run(fake::FakeRunOptions{});
  const Scene a = frame_scene(record, 1, 250, SceneOptions{});
  const Scene b = frame_scene(record, 1, 250, SceneOptions{});
  SurfacePtr image_a = render_scene_image(a, 640, 360);
  SurfacePtr image_b = render_scene_image(b, 640, 360);
  EXPECT_EQ(encode_png(image_a.get()), encode_png(image_b.get()));

  // PDF: the creation date is fixed, so two files are byte-identical.
  const auto dir = std::filesystem::temp_directory_path() / "slamlab_render_pdf_test";
  std::filesystem::create_directories(dir);
  const DrawFunction draw = [&a](cairo_t* cr, double w, double h) {
    const FrameLayout layout = frame_layout(w, h);
    draw_scene(cr, a, layout, frame_view(a, layout));
  };
  std::string error;
  ASSERT_TRUE(save_pdf(draw, 640, 360, (dir / "a.pdf").string(), &error)) << error;
  ASSERT_TRUE(save_pdf(draw, 640, 360, (dir / "b.pdf").string(), &error)) << error;
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(slurp(dir / "a.pdf"), slurp(dir / "b.pdf"));
  EXPECT_GT(slurp(dir / "a.pdf").size(), 1000u);
  std::filesystem::remove_all(dir);
}

// Our PNG encoder's output decodes (through Cairo's libpng reader) to the same pixels.
TEST(RenderScene, PngEncoderRoundTripsThroughLibpng) {
  const RunRecord record = small_localization_run();
  SurfacePtr image = render_scene_image(frame_scene(record, 0, 60, SceneOptions{}), 320, 180);
  const auto path = std::filesystem::temp_directory_path() / "slamlab_png_roundtrip.png";
  std::string error;
  // Levels 1 to 3 are zlib's with our own wrapper and checksum, above libdeflate's.
  for (const PngSettings settings : {PngSettings{2, 0}, PngSettings{2, 1}, PngSettings{2, 2},
                                     PngSettings{1, 2}, PngSettings{6, 2}, PngSettings{9, 0}}) {
    const int filter = settings.filter;
    ASSERT_TRUE(write_png(image.get(), path.string(), &error, settings)) << error;
    SurfacePtr decoded(cairo_image_surface_create_from_png(path.c_str()));
    ASSERT_EQ(cairo_surface_status(decoded.get()), CAIRO_STATUS_SUCCESS);
    for (int y = 0; y < 180; y += 7) {
      for (int x = 0; x < 320; x += 5) {
        const Pixel p = pixel_at(image.get(), x, y), q = pixel_at(decoded.get(), x, y);
        ASSERT_TRUE(p.r == q.r && p.g == q.g && p.b == q.b)
            << "level " << settings.level << " filter " << filter << " at " << x << "," << y;
      }
    }
  }
  std::filesystem::remove(path);
}

// A small committed reference frame; fonts or antialiasing may differ slightly between
// machines, so the comparison allows small differences. Regenerate with
// SLAMLAB_UPDATE_REFERENCE=1 after an intended change (and look at the picture).
TEST(RenderScene, MatchesTheCommittedReferenceImage) {
  const std::string reference =
      std::string(SLAMLAB_SOURCE_DIR) + "/tests/render/reference_frame_320x180.png";
  const RunRecord record = fake::fake_run(fake::FakeRunOptions{200, Problem::kSlam, {"ekf"}, 4.0});
  SurfacePtr image = render_scene_image(frame_scene(record, 0, 150, SceneOptions{}), 320, 180);
  if (std::getenv("SLAMLAB_UPDATE_REFERENCE")) {
    std::string error;
    ASSERT_TRUE(write_png(image.get(), reference, &error, PngSettings{9, 2})) << error;
  }
  SurfacePtr expected(cairo_image_surface_create_from_png(reference.c_str()));
  ASSERT_EQ(cairo_surface_status(expected.get()), CAIRO_STATUS_SUCCESS) << "missing " << reference;
  ASSERT_EQ(cairo_image_surface_get_width(expected.get()), 320);
  ASSERT_EQ(cairo_image_surface_get_height(expected.get()), 180);
  double sum = 0;
  int large = 0;
  for (int y = 0; y < 180; ++y) {
    for (int x = 0; x < 320; ++x) {
      const Pixel p = pixel_at(image.get(), x, y), q = pixel_at(expected.get(), x, y);
      const int d = std::max({std::abs(p.r - q.r), std::abs(p.g - q.g), std::abs(p.b - q.b)});
      sum += d;
      large += d > 64 ? 1 : 0;
    }
  }
  EXPECT_LT(sum / (320.0 * 180.0), 2.0) << "mean difference per pixel";
  EXPECT_LT(large, 320 * 180 / 200) << "pixels that differ strongly";
}

TEST(RenderScene, FrameStepsGiveAbout200FramesAndTheLastStep) {
  const std::vector<int> steps = frame_steps(1234, 0);
  EXPECT_GE(steps.size(), 190u);
  EXPECT_LE(steps.size(), 210u);
  EXPECT_EQ(steps.front(), 0);
  EXPECT_EQ(steps.back(), 1233);
  const std::vector<int> every = frame_steps(25, 10);
  EXPECT_EQ(every, (std::vector<int>{0, 10, 20, 24}));
  EXPECT_EQ(frame_steps(1, 0), (std::vector<int>{0}));
  EXPECT_TRUE(frame_steps(0, 0).empty());
}

TEST(RenderScene, SlamLandmarksAppearWhenFirstSeen) {
  const RunRecord record = fake::fake_run(fake::FakeRunOptions{});
  const Scene early = frame_scene(record, 0, 0, SceneOptions{});
  const Scene late = frame_scene(record, 0, 399, SceneOptions{});
  EXPECT_LT(early.estimates[0].landmarks.size(), late.estimates[0].landmarks.size());
  EXPECT_EQ(late.estimates[0].landmarks.size(),
            record.filters[0].snapshots.back().landmarks.size());
}

TEST(RenderScene, InfoLinesCountClutterSightingsApart) {
  RunRecord record = fake::fake_run(fake::FakeRunOptions{});
  int k = 0;
  while (k < static_cast<int>(record.scan.size()) &&
         record.scan[static_cast<std::size_t>(k)].size() < 2)
    ++k;
  ASSERT_LT(k, static_cast<int>(record.scan.size()))
      << "the fake run sees two landmarks at some step";
  const std::size_t seen = record.scan[static_cast<std::size_t>(k)].size();
  auto has_line = [](const Scene& scene, const std::string& text) {
    return std::find(scene.info_lines.begin(), scene.info_lines.end(), text) !=
           scene.info_lines.end();
  };
  EXPECT_TRUE(has_line(frame_scene(record, 0, k, SceneOptions{}),
                       "landmarks seen now  " + std::to_string(seen)));
  record.scan_truth.assign(record.scan.size(), {});
  record.scan_truth[static_cast<std::size_t>(k)].assign(seen, SightingTruth{false, 1});
  record.scan_truth[static_cast<std::size_t>(k)].back().clutter = true;
  EXPECT_TRUE(has_line(frame_scene(record, 0, k, SceneOptions{}),
                       "sightings now  " + std::to_string(seen) + " (1 clutter)"));
}

TEST(RenderScene, WorkspaceHoldsTheFinalMapButNotAMapFlownOff) {
  RunRecord record = fake::fake_run(fake::FakeRunOptions{});
  ASSERT_FALSE(record.filters[0].snapshots.empty());
  const WorldBounds before = run_workspace(record, false);
  ASSERT_FALSE(before.empty);
  // A landmark started from clutter half a span beyond everything else is shown...
  std::vector<LandmarkEstimate>& final_map = record.filters[0].snapshots.back().landmarks;
  const Eigen::Vector2d beyond(before.max_x_m + 0.5 * before.width_m(), before.min_y_m);
  final_map.push_back(LandmarkEstimate{9001, beyond, Eigen::Matrix2d::Identity() * 1e-4, 1});
  const WorldBounds with_beyond = run_workspace(record, false);
  EXPECT_GE(with_beyond.max_x_m, beyond.x());
  // ...one a hundred spans away (a diverged filter's) is not.
  final_map.push_back(LandmarkEstimate{9002, beyond * 100.0, Eigen::Matrix2d::Identity(), 1});
  const WorldBounds with_far = run_workspace(record, false);
  EXPECT_DOUBLE_EQ(with_far.max_x_m, with_beyond.max_x_m);
  EXPECT_DOUBLE_EQ(with_far.max_y_m, with_beyond.max_y_m);
}

bool is_nice_step(double step) {
  const double exponent = std::floor(std::log10(step));
  const double mantissa = step / std::pow(10.0, exponent);
  return std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
         std::abs(mantissa - 5) < 1e-9 || std::abs(mantissa - 10) < 1e-9;
}

TEST(Plot, TicksAreNiceNumbersCoveringTheRange) {
  const double ranges[][2] = {{0, 7.3},     {-0.034, 0.029}, {0, 1234},
                              {12.5, 13.1}, {-3, 3},         {0.001, 0.0042}};
  for (const auto& r : ranges) {
    const std::vector<double> ticks = nice_ticks(r[0], r[1], 6);
    ASSERT_GE(ticks.size(), 3u) << r[0] << ".." << r[1];
    EXPECT_LE(ticks.size(), 13u);
    const double step = ticks[1] - ticks[0];
    EXPECT_TRUE(is_nice_step(step)) << step;
    for (double t : ticks) {
      EXPECT_GE(t, r[0] - 1e-12);
      EXPECT_LE(t, r[1] + 1e-12);
      EXPECT_NEAR(t / step, std::round(t / step), 1e-6)
          << "tick " << t << " is a multiple of " << step;
    }
  }
  EXPECT_EQ(nice_ticks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(format_tick(0.25, 0.05), "0.25");
  EXPECT_EQ(format_tick(-1.5, 0.5), "-1.5");
  EXPECT_EQ(format_tick(10, 2), "10");
  EXPECT_EQ(log_ticks(0.1, 10), (std::vector<double>{0.1, 0.2, 0.5, 1, 2, 5, 10}));
  EXPECT_EQ(log_ticks(0.001, 1000).size(), 7u);  // wide: decades only
}

TEST(Plot, DataMapToTheRightPixels) {
  PlotSpec spec;
  spec.x_label = "time [s]";
  spec.y_label = "error [m]";
  spec.x_min = 0;
  spec.x_max = 10;
  spec.y_min = -1;
  spec.y_max = 1;
  Series points;
  points.kind = Series::Kind::kPoints;
  points.colour = Rgba::hex(0xff0000);
  points.x = {2.5};
  points.y = {0.5};
  points.point_radius_px = 4;
  spec.series.push_back(points);
  spec.legend = false;
  SurfacePtr image = make_image_surface(600, 400);
  ContextPtr cr = make_context(image.get());
  const PlotLayout layout = layout_plot(spec, {0, 0, 600, 400});
  EXPECT_NEAR(layout.x.to_pixel(0), layout.data.x_px, 1e-9);
  EXPECT_NEAR(layout.x.to_pixel(10), layout.data.right(), 1e-9);
  EXPECT_NEAR(layout.y.to_pixel(-1), layout.data.bottom(), 1e-9);
  EXPECT_NEAR(layout.y.to_pixel(1), layout.data.y_px, 1e-9);
  EXPECT_NEAR(layout.x.to_pixel(2.5), layout.data.x_px + 0.25 * layout.data.width_px, 1e-9);
  EXPECT_NEAR(layout.y.to_pixel(0.5), layout.data.y_px + 0.25 * layout.data.height_px, 1e-9);
  cairo_set_source_rgb(cr.get(), 1, 1, 1);
  cairo_paint(cr.get());
  draw_plot(cr.get(), spec, layout);
  const Pixel p = pixel_at(image.get(), layout.x.to_pixel(2.5), layout.y.to_pixel(0.5));
  EXPECT_GT(p.r, 200);
  EXPECT_LT(p.g, 90);
  const Pixel away =
      pixel_at(image.get(), layout.x.to_pixel(7.5) + 0.5, layout.y.to_pixel(-0.3) + 0.5);
  EXPECT_GT(away.g, 200);  // background there
  // Log axis: a decade is the same distance wherever it is.
  Axis log_axis{0.01, 100, 400, 0, true};
  EXPECT_NEAR(log_axis.to_pixel(1) - log_axis.to_pixel(0.1),
              log_axis.to_pixel(100) - log_axis.to_pixel(10), 1e-9);
}

}  // namespace
}  // namespace slamlab::render
