// The geometry side of the 3-D view: scenes with the full pose covariance, run-wide
// settings, sizes, the camera and the ellipsoid. No OpenGL here, so tests and the renderer
// compute the same numbers.

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "render/plot.hpp"
#include "render/view3d.hpp"

namespace slamlab::render {

namespace {

void add_covariances(const RunRecord& record, const std::vector<int>& filter_indices, int step, Scene3d* out) {
  for (int index : filter_indices) {
    const FilterTrack& track = record.filters.at(static_cast<std::size_t>(index));
    const int last = steps_run(record, track) - 1;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    bool has = false;
    if (last >= 0) {
      // The same step the Scene's estimate was clamped to (scene.cpp).
      const auto k = static_cast<std::size_t>(std::clamp(step, 0, last));
      if (k < track.pose_cov.size() && track.pose_cov[k].allFinite() && track.pose_cov[k].trace() > 0) {
        cov = track.pose_cov[k];
        has = true;
      }
    }
    out->pose_cov.push_back(cov);
    out->has_pose_cov.push_back(has);
  }
}

// The covariance in drawn units: heading turned into metres of height.
Eigen::Matrix3d drawn_covariance(const Eigen::Matrix3d& cov, double heading_scale_m_per_rad) {
  const Eigen::DiagonalMatrix<double, 3> s(1.0, 1.0, heading_scale_m_per_rad);
  const Eigen::Matrix3d c = s * cov * s;
  return 0.5 * (c + c.transpose());
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d f = (target - eye).normalized();
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d perspective(double fovy_rad, double aspect, double near_m, double far_m) {
  const double t = 1.0 / std::tan(fovy_rad / 2);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (far_m + near_m) / (near_m - far_m);
  m(2, 3) = 2 * far_m * near_m / (near_m - far_m);
  m(3, 2) = -1;
  return m;
}

constexpr double kFovyRad = 30.0 * M_PI / 180.0;
// Where the framed points go in normalized device coordinates: the right quarter is the
// legend's, the top strip the title's.
constexpr double kBoxLeft = -0.95, kBoxRight = 0.47, kBoxBottom = -0.93, kBoxTop = 0.78;

Camera3d make_camera(const Eigen::Vector3d& target, const Eigen::Vector3d& direction, double distance_m,
                     double near_m, double far_m, int width_px, int height_px) {
  Camera3d camera;
  camera.width_px = width_px;
  camera.height_px = height_px;
  camera.target_m = target;
  camera.eye_m = target + distance_m * direction;
  camera.view = look_at(camera.eye_m, target, Eigen::Vector3d::UnitZ());
  camera.projection = perspective(kFovyRad, static_cast<double>(width_px) / height_px, near_m, far_m);
  return camera;
}

// The smallest distance along `direction` at which the points fit the box, the box centred
// on them: a few rounds of (bisect the distance, shift the target sideways).
Camera3d fit_camera(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& direction, int width_px,
                    int height_px) {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) target += p;
  target /= static_cast<double>(points.size());
  double radius = 1e-3;
  for (const Eigen::Vector3d& p : points) radius = std::max(radius, (p - target).norm());
  auto ndc_box = [&](const Camera3d& c, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
    *lo = Eigen::Vector2d::Constant(1e300);
    *hi = Eigen::Vector2d::Constant(-1e300);
    for (const Eigen::Vector3d& p : points) {
      const Eigen::Vector4d clip = c.projection * c.view * p.homogeneous();
      if (clip.w() <= 1e-9) return false;
      const Eigen::Vector2d ndc = clip.head<2>() / clip.w();
      *lo = lo->cwiseMin(ndc);
      *hi = hi->cwiseMax(ndc);
    }
    return true;
  };
  const double aspect = static_cast<double>(width_px) / height_px;
  double distance = 3 * radius;
  for (int round = 0; round < 5; ++round) {
    double near_d = 0.05 * radius, far_d = 400 * radius;
    for (int i = 0; i < 50; ++i) {
      const double d = 0.5 * (near_d + far_d);
      Eigen::Vector2d lo, hi;
      const Camera3d c = make_camera(target, direction, d, 1e-3 * radius, 1e4 * radius, width_px, height_px);
      const bool fits = ndc_box(c, &lo, &hi) && hi.x() - lo.x() <= kBoxRight - kBoxLeft &&
                        hi.y() - lo.y() <= kBoxTop - kBoxBottom;
      (fits ? far_d : near_d) = d;
    }
    distance = far_d;
    const Camera3d c = make_camera(target, direction, distance, 1e-3 * radius, 1e4 * radius, width_px, height_px);
    Eigen::Vector2d lo, hi;
    if (!ndc_box(c, &lo, &hi)) break;
    const Eigen::Vector2d off = 0.5 * (lo + hi) - Eigen::Vector2d(0.5 * (kBoxLeft + kBoxRight), 0.5 * (kBoxBottom + kBoxTop));
    const Eigen::Vector3d right = c.view.block<1, 3>(0, 0).transpose();
    const Eigen::Vector3d up = c.view.block<1, 3>(1, 0).transpose();
    const double half_h = distance * std::tan(kFovyRad / 2);
    target += right * off.x() * half_h * aspect + up * off.y() * half_h;
  }
  // Depth range: everything framed, and the floor well beyond it.
  return make_camera(target, direction, distance, 0.02 * distance, distance + 60 * radius, width_px, height_px);
}

}  // namespace

Scene3d frame_scene3d(const RunRecord& record, int filter_index, int step, const SceneOptions& options) {
  Scene3d out;
  out.scene = frame_scene(record, filter_index, step, options);
  add_covariances(record, {filter_index}, step, &out);
  return out;
}

Scene3d final_scene3d(const RunRecord& record, const std::vector<int>& filter_indices, const SceneOptions& options) {
  Scene3d out;
  out.scene = final_scene(record, filter_indices, options);
  add_covariances(record, filter_indices, std::max(0, record.step_count() - 1), &out);
  return out;
}

bool parse_camera_mode(const std::string& text, CameraMode* mode) {
  if (text == "fixed") *mode = CameraMode::kFixed;
  else if (text == "follow") *mode = CameraMode::kFollow;
  else return false;
  return true;
}

View3dSizes view3d_sizes(const Scene& scene) {
  View3dSizes s;
  const WorldBounds& w = scene.workspace;
  s.span_m = w.empty ? 1.0 : std::max({w.width_m(), w.height_m(), 1.0});
  s.pillar_radius_m = 0.011 * s.span_m;
  s.pillar_height_m = 0.065 * s.span_m;
  s.robot_radius_m = 0.019 * s.span_m;
  s.robot_height_m = 0.016 * s.span_m;
  s.landmark_disc_radius_m = 0.016 * s.span_m;
  s.landmark_disc_height_m = 0.005 * s.span_m;
  s.line_width_m = 0.0032 * s.span_m;
  return s;
}

View3dFloor view3d_floor(const Scene& scene) {
  const View3dSizes sizes = view3d_sizes(scene);
  View3dFloor f;
  f.grid_step_m = sizes.span_m <= 30 ? 1.0 : nice_number(sizes.span_m / 24.0, true);
  const WorldBounds& w = scene.workspace;
  const double step = f.grid_step_m;
  f.min_x_m = std::floor((w.empty ? -0.5 : w.min_x_m) / step) * step;
  f.max_x_m = std::ceil((w.empty ? 0.5 : w.max_x_m) / step) * step;
  f.min_y_m = std::floor((w.empty ? -0.5 : w.min_y_m) / step) * step;
  f.max_y_m = std::ceil((w.empty ? 0.5 : w.max_y_m) / step) * step;
  return f;
}

Eigen::Vector3d pillar_top_m(const Scene& scene, const Landmark& landmark) {
  return {landmark.x_m, landmark.y_m, view3d_sizes(scene).pillar_height_m};
}

View3dSettings view3d_settings(const RunRecord& record, const SceneOptions& options, CameraMode camera,
                               double heading_scale_m_per_rad) {
  View3dSettings settings;
  settings.camera = camera;
  std::vector<double> ratios, heading_sigmas;
  for (const FilterTrack& track : record.filters) {
    for (const Eigen::Matrix3d& p : track.pose_cov) {
      if (!p.allFinite() || p(2, 2) <= 0) continue;
      const Eigen::Matrix2d xy = 0.5 * (p.topLeftCorner<2, 2>() + p.topLeftCorner<2, 2>().transpose());
      const double major = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(xy).eigenvalues()(1)));
      ratios.push_back(major / std::sqrt(p(2, 2)));
      heading_sigmas.push_back(std::sqrt(p(2, 2)));
    }
  }
  if (heading_scale_m_per_rad > 0) {
    settings.heading_scale_m_per_rad = heading_scale_m_per_rad;
  } else {
    const double ratio = median(ratios);
    settings.heading_scale_m_per_rad = ratio > 0 ? std::clamp(nice_number(ratio, true), 1e-3, 1e4) : 1.0;
  }
  Scene probe;
  probe.workspace = run_workspace(record);
  const View3dSizes sizes = view3d_sizes(probe);
  // High enough that the typical ellipsoid floats above the robot, constant over the run.
  const double typical_half_height_m = options.ellipse_sigma * options.ellipse_magnification *
                                       settings.heading_scale_m_per_rad * median(heading_sigmas);
  settings.ellipsoid_center_height_m =
      sizes.robot_height_m * 1.6 + std::min(1.15 * typical_half_height_m, 0.25 * sizes.span_m);
  return settings;
}

Eigen::Vector3d Camera3d::project(const Eigen::Vector3d& world_m) const {
  const Eigen::Vector4d clip = projection * view * world_m.homogeneous();
  if (clip.w() <= 1e-12) return {0.0, 0.0, 2.0};
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  return {0.5 * (ndc.x() + 1.0) * width_px, 0.5 * (1.0 - ndc.y()) * height_px, ndc.z()};
}

Camera3d view3d_camera(const Scene3d& scene3d, const View3dSettings& settings, int width_px, int height_px) {
  const Scene& scene = scene3d.scene;
  const View3dSizes sizes = view3d_sizes(scene);
  // From the south-south-west, 40 degrees above the floor: x runs left to right, y away.
  const double elevation = 40.0 * M_PI / 180.0;
  const Eigen::Vector2d horizontal = Eigen::Vector2d(-0.42, -1.0).normalized();
  const Eigen::Vector3d direction(std::cos(elevation) * horizontal.x(), std::cos(elevation) * horizontal.y(),
                                  std::sin(elevation));
  const double top_m = std::max(sizes.pillar_height_m, settings.ellipsoid_center_height_m * 1.3);
  std::vector<Eigen::Vector3d> points;
  if (settings.camera == CameraMode::kFollow) {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    if (scene.has_truth) centre = scene.true_pose.head<2>();
    else if (!scene.estimates.empty()) centre = scene.estimates.front().pose.head<2>();
    const double radius = std::clamp(scene.sensor_range_m > 0 ? 1.25 * scene.sensor_range_m : 0.25 * sizes.span_m,
                                     0.12 * sizes.span_m, 0.5 * sizes.span_m);
    for (int i = 0; i < 16; ++i) {
      const double a = 2 * M_PI * i / 16;
      const Eigen::Vector2d p = centre + radius * Eigen::Vector2d(std::cos(a), std::sin(a));
      points.emplace_back(p.x(), p.y(), 0.0);
    }
    points.emplace_back(centre.x(), centre.y(), top_m);
  } else {
    // The whole floor and, in front of and left of it, room for the tick labels.
    const View3dFloor f = view3d_floor(scene);
    const double x0 = f.min_x_m - 1.2 * f.grid_step_m, x1 = f.max_x_m;
    const double y0 = f.min_y_m - 1.3 * f.grid_step_m, y1 = f.max_y_m;
    for (double z : {0.0, top_m}) {
      for (double x : {x0, x1}) {
        for (double y : {y0, y1}) points.emplace_back(x, y, z);
      }
    }
  }
  return fit_camera(points, direction, width_px, height_px);
}

bool pose_ellipsoid(const Scene3d& scene3d, const View3dSettings& settings, std::size_t index,
                    Eigen::Vector3d* centre_m, Eigen::Matrix3d* axes_m) {
  const Scene& scene = scene3d.scene;
  if (index >= scene.estimates.size() || index >= scene3d.pose_cov.size() || !scene3d.has_pose_cov[index]) return false;
  const Eigen::Matrix3d c = drawn_covariance(scene3d.pose_cov[index], settings.heading_scale_m_per_rad);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(c);
  if (solver.info() != Eigen::Success) return false;
  Eigen::Matrix3d v = solver.eigenvectors();
  if (v.determinant() < 0) v.col(0) = -v.col(0);  // right-handed: the mesh keeps its winding
  // A flat direction (zero variance) still gets a sliver of thickness, so normals exist.
  const Eigen::Vector3d values = solver.eigenvalues().cwiseMax(1e-12 * std::max(1e-300, solver.eigenvalues().maxCoeff()));
  const double k = scene.ellipse_sigma * scene.ellipse_magnification;
  *axes_m = k * v * values.cwiseSqrt().asDiagonal();
  *centre_m = Eigen::Vector3d(scene.estimates[index].pose.x(), scene.estimates[index].pose.y(),
                              settings.ellipsoid_center_height_m);
  return axes_m->allFinite();
}

std::vector<Eigen::Vector3d> pose_ellipsoid_points(const Scene3d& scene3d, const View3dSettings& settings,
                                                   std::size_t index, int rings) {
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d centre;
  Eigen::Matrix3d a;
  if (!pose_ellipsoid(scene3d, settings, index, &centre, &a)) return points;
  for (int i = 0; i <= rings; ++i) {
    const double polar = M_PI * i / rings;
    for (int j = 0; j < 2 * rings; ++j) {
      const double azimuth = M_PI * j / rings;
      const Eigen::Vector3d u(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), std::cos(polar));
      points.push_back(centre + a * u);
    }
  }
  return points;
}

}  // namespace slamlab::render
