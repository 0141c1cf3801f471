// The 3-D view: pixels where the public camera says things are, the ellipsoid as wide as
// the covariance makes it, identical bytes for identical input, and render_run writing the
// 3-D frames, figures and report sections (or saying why not).

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "render/cairo_util.hpp"
#include "render/fake_run.hpp"
#include "render/render.hpp"
#include "render/view3d.hpp"

namespace slamlab::render {
namespace {

namespace fs = std::filesystem;

struct Rgb {
  int r = 0, g = 0, b = 0;
};

Rgb pixel(cairo_surface_t* image, int x, int y) {
  const unsigned char* data = cairo_image_surface_get_data(image);
  const int stride = cairo_image_surface_get_stride(image);
  const unsigned char* p = data + static_cast<std::ptrdiff_t>(y) * stride + 4 * x;  // B, G, R, X
  return {p[2], p[1], p[0]};
}

std::vector<unsigned char> bytes_of(cairo_surface_t* image) {
  const unsigned char* data = cairo_image_surface_get_data(image);
  const std::size_t n = static_cast<std::size_t>(cairo_image_surface_get_stride(image)) *
                        static_cast<std::size_t>(cairo_image_surface_get_height(image));
  return {data, data + n};
}

// A fixed scene: two pillars, one estimate with a known covariance, no truth.
Scene fixed_scene(const Eigen::Matrix3d& cov) {
  Scene scene;
  scene.title = "test scene";
  scene.subtitle = "step 0";
  scene.workspace.include({-1, -1});
  scene.workspace.include({9, 7});
  scene.true_landmarks = {{1, 1.5, 5.5, 0}, {2, 7.5, 0.5, 0}};
  scene.has_truth = false;
  scene.show_rays = false;
  scene.show_sensor = false;
  SceneEstimate e;
  e.filter = "ekf";
  e.colour = filter_colour("ekf", 0);
  e.pose = Pose2(4.0, 3.0, 0.3);
  e.trajectory_m = {{4.0, 3.0}};
  e.pose_cov = cov;
  e.has_pose_cov = true;
  scene.estimates.push_back(e);
  return scene;
}

Eigen::Matrix3d diagonal_cov(double sx, double sy, double sh) {
  return Eigen::Vector3d(sx * sx, sy * sy, sh * sh).asDiagonal();
}

View3dSettings test_settings() {
  View3dSettings settings;
  settings.heading_scale_m_per_rad = 10.0;
  settings.ellipsoid_center_height_m = 1.2;
  return settings;
}

std::unique_ptr<View3dRenderer> make_renderer() {
  std::string error;
  std::unique_ptr<View3dRenderer> renderer = View3dRenderer::create(&error);
  EXPECT_TRUE(renderer) << error;
  return renderer;
}

TEST(View3d, PillarTopHasThePillarColourWhereTheCameraProjectsIt) {
  const Scene scene = fixed_scene(diagonal_cov(0.2, 0.1, 0.02));
  const View3dSettings settings = test_settings();
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  std::string error;
  ASSERT_TRUE(renderer->render(scene, settings, 1280, 720, &error)) << error;
  const Camera3d camera = view3d_camera(scene, settings, 1280, 720);
  for (const Landmark& l : scene.true_landmarks) {
    const Eigen::Vector3d p = camera.project(pillar_top_m(scene, l));
    ASSERT_GT(p.x(), 0);
    ASSERT_LT(p.x(), 1280);
    ASSERT_GT(p.y(), 0);
    ASSERT_LT(p.y(), 720);
    const Rgb c = pixel(renderer->image(), static_cast<int>(p.x()), static_cast<int>(p.y()));
    // The top faces the light: the 2-D colour within a few percent.
    const Rgba& g = colours::kLandmark;
    EXPECT_NEAR(c.r, 255 * g.r, 22) << "landmark " << l.id;
    EXPECT_NEAR(c.g, 255 * g.g, 22) << "landmark " << l.id;
    EXPECT_NEAR(c.b, 255 * g.b, 22) << "landmark " << l.id;
    // And well above the pillar (over the floor or sky) it is not green.
    const Rgb above =
        pixel(renderer->image(), static_cast<int>(p.x()), static_cast<int>(p.y()) - 40);
    EXPECT_FALSE(above.g > above.r + 40 && above.g > above.b + 40) << "landmark " << l.id;
  }
}

TEST(View3d, EllipsoidAxesFollowTheCovariance) {
  // Correlated x-heading: the ellipsoid is tilted, and its extent along each axis is
  // sigma * sqrt of the diagonal (heading times the scale).
  Eigen::Matrix3d cov = diagonal_cov(0.2, 0.1, 0.03);
  cov(0, 2) = cov(2, 0) = 0.7 * 0.2 * 0.03;
  const Scene scene = fixed_scene(cov);
  const View3dSettings settings = test_settings();
  const std::vector<Eigen::Vector3d> points = pose_ellipsoid_points(scene, settings, 0, 200);
  ASSERT_FALSE(points.empty());
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  EXPECT_NEAR(hi.x() - lo.x(), 2 * 3 * 0.2, 1e-3);
  EXPECT_NEAR(hi.y() - lo.y(), 2 * 3 * 0.1, 1e-3);
  EXPECT_NEAR(hi.z() - lo.z(), 2 * 3 * 0.03 * settings.heading_scale_m_per_rad, 1e-3);
  EXPECT_NEAR(0.5 * (hi.z() + lo.z()), settings.ellipsoid_center_height_m, 1e-9);
}

// Columns of pixels that differ between two renders, in a window.
void differing_columns(cairo_surface_t* a, cairo_surface_t* b, int x0, int x1, int y0, int y1,
                       int* left, int* right) {
  *left = 1 << 30;
  *right = -1;
  for (int y = std::max(0, y0); y < std::min(cairo_image_surface_get_height(a), y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(cairo_image_surface_get_width(a), x1); ++x) {
      const Rgb p = pixel(a, x, y), q = pixel(b, x, y);
      if (std::abs(p.r - q.r) + std::abs(p.g - q.g) + std::abs(p.b - q.b) > 12) {
        *left = std::min(*left, x);
        *right = std::max(*right, x);
      }
    }
  }
}

TEST(View3d, EllipsoidSilhouetteHasTheWidthTheCovarianceGives) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  const View3dSettings settings = test_settings();
  for (double sx : {0.25, 0.5}) {
    const Scene with = fixed_scene(diagonal_cov(sx, 0.15, 0.03));
    Scene without = with;
    without.estimates[0].has_pose_cov =
        false;  // same scene, no ellipsoid: the difference is the ellipsoid
    std::string error;
    ASSERT_TRUE(renderer->render(without, settings, 1280, 720, &error)) << error;
    const std::vector<unsigned char> plain = bytes_of(renderer->image());
    ASSERT_TRUE(renderer->render(with, settings, 1280, 720, &error)) << error;
    SurfacePtr plain_image(cairo_image_surface_create_for_data(
        const_cast<unsigned char*>(plain.data()), CAIRO_FORMAT_RGB24, 1280, 720, 1280 * 4));
    // Expected silhouette: the ellipsoid's surface through the same camera.
    const Camera3d camera = view3d_camera(with, settings, 1280, 720);
    double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
    for (const Eigen::Vector3d& p : pose_ellipsoid_points(with, settings, 0, 120)) {
      const Eigen::Vector3d q = camera.project(p);
      lo_x = std::min(lo_x, q.x());
      hi_x = std::max(hi_x, q.x());
      lo_y = std::min(lo_y, q.y());
      hi_y = std::max(hi_y, q.y());
    }
    int left = 0, right = 0;
    differing_columns(renderer->image(), plain_image.get(), static_cast<int>(lo_x) - 30,
                      static_cast<int>(hi_x) + 30, static_cast<int>(lo_y) - 30,
                      static_cast<int>(hi_y) + 30, &left, &right);
    ASSERT_GE(right, left) << "no ellipsoid drawn";
    const double expected_width = hi_x - lo_x;
    EXPECT_GT(expected_width, 20.0);
    EXPECT_NEAR(right + 1 - left, expected_width, 3.0) << "sigma_x " << sx;
    EXPECT_NEAR(left, lo_x, 2.0) << "sigma_x " << sx;
    EXPECT_NEAR(right + 1, hi_x, 2.0) << "sigma_x " << sx;
  }
}

// A tentative landmark is a small hollow ring flat on the floor: the pixels it changes near
// it lie on the ring through the camera, and its centre shows the floor as without it.
TEST(View3d, TentativeLandmarkIsASmallHollowRingOnTheFloor) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  const View3dSettings settings = test_settings();
  const Scene without = fixed_scene(diagonal_cov(0.2, 0.1, 0.02));
  Scene with = without;
  const Eigen::Vector2d at_m(6.0, 5.0);
  with.estimates[0].provisional_m = {at_m};
  std::string error;
  ASSERT_TRUE(renderer->render(without, settings, 1280, 720, &error)) << error;
  const std::vector<unsigned char> plain = bytes_of(renderer->image());
  ASSERT_TRUE(renderer->render(with, settings, 1280, 720, &error)) << error;
  SurfacePtr plain_image(cairo_image_surface_create_for_data(
      const_cast<unsigned char*>(plain.data()), CAIRO_FORMAT_RGB24, 1280, 720, 1280 * 4));
  const Camera3d camera = view3d_camera(with, settings, 1280, 720);
  const View3dSizes sizes = view3d_sizes(with);
  // The ring's outer edge through the camera.
  const double outer_m = 0.45 * sizes.landmark_disc_radius_m + 0.5 * 0.9 * sizes.line_width_m;
  double lo_x = 1e9, hi_x = -1e9;
  for (int k = 0; k < 72; ++k) {
    const double a = 2 * M_PI * k / 72;
    const Eigen::Vector3d q =
        camera.project({at_m.x() + outer_m * std::cos(a), at_m.y() + outer_m * std::sin(a), 0});
    lo_x = std::min(lo_x, q.x());
    hi_x = std::max(hi_x, q.x());
  }
  const Eigen::Vector3d centre = camera.project({at_m.x(), at_m.y(), 0});
  // Around the ring (the legend gains a line for it too).
  const int cx = static_cast<int>(centre.x()), cy = static_cast<int>(centre.y());
  int left = 0, right = 0;
  differing_columns(renderer->image(), plain_image.get(), cx - 80, cx + 80, cy - 80, cy + 80, &left,
                    &right);
  ASSERT_GE(right, left) << "no ring drawn";
  EXPECT_GT(hi_x - lo_x, 6.0);
  EXPECT_LT(hi_x - lo_x, 40.0);  // small: a fraction of a landmark disc
  EXPECT_NEAR(left, lo_x, 2.0);
  EXPECT_NEAR(right + 1, hi_x, 2.0);
  // Hollow: the centre is the floor, unchanged.
  const Rgb inside = pixel(renderer->image(), cx, cy), floor = pixel(plain_image.get(), cx, cy);
  EXPECT_EQ(inside.r, floor.r);
  EXPECT_EQ(inside.g, floor.g);
  EXPECT_EQ(inside.b, floor.b);
}

TEST(View3d, IdenticalInputGivesIdenticalBytes) {
  const RunRecord record = fake::fake_run(fake::FakeRunOptions{200, Problem::kSlam, {"ekf"}, 4.0});
  const View3dSettings settings = view3d_settings(record, SceneOptions{}, CameraMode::kFixed);
  const Scene scene = frame_scene(record, 0, 150, SceneOptions{});
  auto a = make_renderer();
  auto b = make_renderer();
  ASSERT_TRUE(a && b);
  std::string error;
  ASSERT_TRUE(a->render(scene, settings, 640, 360, &error)) << error;
  const std::vector<unsigned char> first = bytes_of(a->image());
  ASSERT_TRUE(a->render(frame_scene(record, 0, 20, SceneOptions{}), settings, 640, 360, &error))
      << error;
  ASSERT_TRUE(a->render(scene, settings, 640, 360, &error)) << error;
  EXPECT_TRUE(first == bytes_of(a->image())) << "same renderer, same scene";
  ASSERT_TRUE(b->render(scene, settings, 640, 360, &error)) << error;
  EXPECT_TRUE(first == bytes_of(b->image())) << "another renderer, same scene";
}

TEST(View3d, CamerasFrameWhatTheyShould) {
  const RunRecord record = fake::fake_run(fake::FakeRunOptions{200, Problem::kSlam, {"ekf"}, 4.0});
  const Scene scene = frame_scene(record, 0, 120, SceneOptions{});
  View3dSettings settings = view3d_settings(record, SceneOptions{}, CameraMode::kFixed);
  const Camera3d fixed = view3d_camera(scene, settings, 1280, 720);
  for (const Landmark& l : record.true_landmarks) {
    const Eigen::Vector3d p = fixed.project(pillar_top_m(scene, l));
    EXPECT_GT(p.x(), 0);
    EXPECT_LT(p.x(), 1280);
    EXPECT_GT(p.y(), 0.05 * 720) << "below the title";
    EXPECT_LT(p.y(), 720);
    EXPECT_FALSE(p.x() > 0.78 * 1280 && p.y() < 0.45 * 720) << "under the legend, top right";
  }
  // The floor fills the picture (it filled a third of it before the framing was fitted).
  const View3dFloor floor = view3d_floor(scene);
  double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
  for (double x : {floor.min_x_m, floor.max_x_m}) {
    for (double y : {floor.min_y_m, floor.max_y_m}) {
      const Eigen::Vector3d p = fixed.project({x, y, 0});
      EXPECT_GE(p.x(), 0);
      EXPECT_LE(p.x(), 1280);
      EXPECT_GE(p.y(), 0);
      EXPECT_LE(p.y(), 720);
      lo_x = std::min(lo_x, p.x());
      hi_x = std::max(hi_x, p.x());
      lo_y = std::min(lo_y, p.y());
      hi_y = std::max(hi_y, p.y());
    }
  }
  EXPECT_GT(hi_x - lo_x, 0.65 * 1280);
  EXPECT_GT(hi_y - lo_y, 0.65 * 720);
  settings.camera = CameraMode::kFollow;
  const Camera3d follow = view3d_camera(scene, settings, 1280, 720);
  const Eigen::Vector3d robot = follow.project({scene.true_pose.x(), scene.true_pose.y(), 0});
  EXPECT_NEAR(robot.x(), 0.5 * (0.5 * (-0.95 + 0.47) + 1) * 1280, 0.12 * 1280);
  EXPECT_NEAR(robot.y(), 360, 0.15 * 720);
  EXPECT_LT((follow.eye_m - follow.target_m).norm(), (fixed.eye_m - fixed.target_m).norm());
  CameraMode mode;
  EXPECT_TRUE(parse_camera_mode("follow", &mode));
  EXPECT_EQ(mode, CameraMode::kFollow);
  EXPECT_FALSE(parse_camera_mode("orbit", &mode));
}

TEST(View3d, HeadingScaleIsANiceNumberFromTheRun) {
  const RunRecord record = fake::fake_run(fake::FakeRunOptions{200, Problem::kSlam, {"ekf"}, 4.0});
  const View3dSettings automatic = view3d_settings(record, SceneOptions{}, CameraMode::kFixed);
  // fake_run: position sigma about 0.1 m, heading sigma 0.01 rad.
  EXPECT_GE(automatic.heading_scale_m_per_rad, 5.0);
  EXPECT_LE(automatic.heading_scale_m_per_rad, 20.0);
  EXPECT_GT(automatic.ellipsoid_center_height_m, 0.0);
  EXPECT_DOUBLE_EQ(
      view3d_settings(record, SceneOptions{}, CameraMode::kFixed, 2.5).heading_scale_m_per_rad,
      2.5);
}

TEST(View3d, MultisamplingBeyondTheDriverIsAClearError) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  View3dSettings settings = test_settings();
  settings.samples = 64;
  std::string error;
  EXPECT_FALSE(
      renderer->render(fixed_scene(diagonal_cov(0.2, 0.1, 0.02)), settings, 320, 180, &error));
  EXPECT_NE(error.find("multisampling"), std::string::npos) << error;
  // The renderer still works afterwards.
  settings.samples = 4;
  EXPECT_TRUE(
      renderer->render(fixed_scene(diagonal_cov(0.2, 0.1, 0.02)), settings, 320, 180, &error))
      << error;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("slamlab_view3d_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

RenderOptions quick_options() {
  RenderOptions o;
  o.width_px = 640;
  o.height_px = 360;
  o.every_steps = 20;
  o.jobs = 2;
  o.ffmpeg_path = "none";
  o.date_text = "2024-01-01 00:00 UTC";
  o.view3d = true;
  return o;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(View3dRenderRun, WritesFramesFigureAndReportSections) {
  const RunRecord record =
      fake::fake_run(fake::FakeRunOptions{101, Problem::kSlam, {"ekf", "ukf"}, 4.0});
  const fs::path out = fresh_dir("run");
  fs::create_directories(out / "frames3d" / "ekf");
  std::ofstream(out / "frames3d" / "ekf" / "frame_000999.png") << "old";
  RenderOptions options = quick_options();
  options.camera = "follow";
  const RenderResult result = render_run(record, fake::fake_metrics(record), options, out.string());
  ASSERT_TRUE(result.ok) << result.error;
  for (const char* f : {"ekf", "ukf"}) {
    EXPECT_TRUE(fs::exists(out / "frames3d" / f / "frame_000001.png"));
    EXPECT_TRUE(
        fs::exists(out / "frames3d" / f / "frame_000006.png"));  // the steps of the 2-D frames
    EXPECT_FALSE(fs::exists(out / "frames3d" / f / "frame_000007.png"));
    EXPECT_TRUE(fs::exists(out / "frames" / f / "frame_000006.png"));
    EXPECT_TRUE(fs::exists(out / "figures" / (std::string(f) + "_3d.png")));
  }
  EXPECT_FALSE(fs::exists(out / "frames3d" / "ekf" / "frame_000999.png"));
  const std::string html = slurp(out / "report.html");
  EXPECT_EQ(count(html, "<h3>3-D view</h3>"), 2u);
  EXPECT_EQ(count(html, "class=\"player\""), 4u);  // a 2-D and a 3-D player per filter
  EXPECT_NE(html.find("camera following the robot"), std::string::npos);
}

TEST(View3dRenderRun, WithoutView3dNothingChanges) {
  const RunRecord record =
      fake::fake_run(fake::FakeRunOptions{61, Problem::kLocalization, {"ekf"}, 4.0});
  const fs::path out = fresh_dir("off");
  RenderOptions options = quick_options();
  options.view3d = false;
  const RenderResult result = render_run(record, fake::fake_metrics(record), options, out.string());
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_FALSE(fs::exists(out / "frames3d"));
  EXPECT_FALSE(fs::exists(out / "figures" / "ekf_3d.png"));
  EXPECT_EQ(slurp(out / "report.html").find("3-D view"), std::string::npos);
}

TEST(View3dRenderRun, AGlFailureKeepsThe2dOutputsAndIsReported) {
  const RunRecord record = fake::fake_run(fake::FakeRunOptions{61, Problem::kSlam, {"ekf"}, 4.0});
  const fs::path out = fresh_dir("fail");
  RenderOptions options = quick_options();
  options.view3d_samples = 64;  // more than llvmpipe (or any driver here) offers
  const RenderResult result = render_run(record, fake::fake_metrics(record), options, out.string());
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.error.find("3-D view"), std::string::npos) << result.error;
  EXPECT_TRUE(fs::exists(out / "frames" / "ekf" / "frame_000001.png"));
  EXPECT_TRUE(fs::exists(out / "figures" / "ekf.png"));
  const std::string html = slurp(out / "report.html");
  EXPECT_NE(html.find("could not be drawn"), std::string::npos);
}

TEST(View3dRenderRun, RejectsAnUnknownCamera) {
  const RunRecord record = fake::fake_run(fake::FakeRunOptions{21, Problem::kSlam, {"ekf"}, 4.0});
  RenderOptions options = quick_options();
  options.camera = "orbit";
  const RenderResult result =
      render_run(record, fake::fake_metrics(record), options, fresh_dir("camera").string());
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.error.find("camera"), std::string::npos);
}

}  // namespace
}  // namespace slamlab::render
