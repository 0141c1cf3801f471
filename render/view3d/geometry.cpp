// The geometry side of the 3-D view: run-wide settings, sizes, the floor and its ticks, and
// the pose ellipsoid. No OpenGL here, so tests and the renderer compute the same numbers.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "render/plot.hpp"
#include "render/view3d.hpp"

namespace slamlab::render {

namespace {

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

}  // namespace

double view3d_font_px(int height_px) { return std::max(8.0, 14.0 * height_px / 720.0); }

bool parse_camera_mode(const std::string& text, CameraMode* mode) {
  if (text == "fixed")
    *mode = CameraMode::kFixed;
  else if (text == "follow")
    *mode = CameraMode::kFollow;
  else
    return false;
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
  f.grid_step_m = nice_number(sizes.span_m / 14.0, true);
  const WorldBounds& w = scene.workspace;
  const double step = f.grid_step_m;
  // Rounded out to whole cells, with a little room so nothing sits on the edge.
  const double margin = 0.01 * sizes.span_m;
  f.min_x_m = std::floor(((w.empty ? -0.5 : w.min_x_m) - margin) / step) * step;
  f.max_x_m = std::ceil(((w.empty ? 0.5 : w.max_x_m) + margin) / step) * step;
  f.min_y_m = std::floor(((w.empty ? -0.5 : w.min_y_m) - margin) / step) * step;
  f.max_y_m = std::ceil(((w.empty ? 0.5 : w.max_y_m) + margin) / step) * step;
  return f;
}

View3dTicks view3d_ticks(const View3dFloor& f) {
  View3dTicks t;
  const double cells = std::max(f.max_x_m - f.min_x_m, f.max_y_m - f.min_y_m) / f.grid_step_m;
  t.step_m = f.grid_step_m * std::max(1.0, std::ceil(cells / 12.0 - 1e-9));
  auto ticks = [&](double lo, double hi, std::vector<double>* out) {
    for (double i = std::floor(lo / t.step_m + 1e-9) + 1; i * t.step_m <= hi + 1e-9 * t.step_m;
         i += 1.0) {
      const double v = i * t.step_m;
      out->push_back(std::abs(v) < 1e-9 * t.step_m ? 0.0 : v);
    }
  };
  ticks(f.min_x_m, f.max_x_m, &t.x_m);
  ticks(f.min_y_m, f.max_y_m, &t.y_m);
  return t;
}

Eigen::Vector3d pillar_top_m(const Scene& scene, const Landmark& landmark) {
  return {landmark.x_m, landmark.y_m, view3d_sizes(scene).pillar_height_m};
}

View3dSettings view3d_settings(const RunRecord& record, const SceneOptions& options,
                               CameraMode camera, double heading_scale_m_per_rad) {
  View3dSettings settings;
  settings.camera = camera;
  std::vector<double> ratios, heading_sigmas;
  for (const FilterTrack& track : record.filters) {
    for (const Eigen::Matrix3d& p : track.pose_cov) {
      if (!p.allFinite() || p(2, 2) <= 0) continue;
      const Eigen::Matrix2d xy =
          0.5 * (p.topLeftCorner<2, 2>() + p.topLeftCorner<2, 2>().transpose());
      const double major = std::sqrt(
          std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(xy).eigenvalues()(1)));
      ratios.push_back(major / std::sqrt(p(2, 2)));
      heading_sigmas.push_back(std::sqrt(p(2, 2)));
    }
  }
  if (heading_scale_m_per_rad > 0) {
    settings.heading_scale_m_per_rad = heading_scale_m_per_rad;
  } else {
    const double ratio = median(ratios);
    settings.heading_scale_m_per_rad =
        ratio > 0 ? std::clamp(nice_number(ratio, true), 1e-3, 1e4) : 1.0;
  }
  Scene probe;
  probe.workspace = run_workspace(record);
  const View3dSizes sizes = view3d_sizes(probe);
  // High enough that the typical ellipsoid floats above the robot, constant over the run.
  const double typical_half_height_m = options.ellipse_sigma * options.ellipse_magnification *
                                       settings.heading_scale_m_per_rad * median(heading_sigmas);
  settings.ellipsoid_center_height_m =
      sizes.robot_height_m * 1.6 + std::min(1.15 * typical_half_height_m, 0.25 * sizes.span_m);
  // The fixed camera frames the top of all but the largest tenth of the ellipsoids.
  std::vector<double> sorted = heading_sigmas;
  std::sort(sorted.begin(), sorted.end());
  const double high_sigma =
      sorted.empty()
          ? 0.0
          : sorted[static_cast<std::size_t>(0.9 * static_cast<double>(sorted.size() - 1))];
  const double high_half_height_m = options.ellipse_sigma * options.ellipse_magnification *
                                    settings.heading_scale_m_per_rad * high_sigma;
  settings.ellipsoid_top_m =
      settings.ellipsoid_center_height_m + std::min(high_half_height_m, 0.3 * sizes.span_m);
  if (record.has_truth) {
    for (const Pose2& pose : record.true_pose) settings.robot_area_m.include(pose.head<2>());
  }
  if (settings.robot_area_m.empty) {
    const WorldBounds& w = probe.workspace;
    for (const FilterTrack& track : record.filters) {
      for (const Pose2& mean : track.mean) {
        if (!w.empty && mean.x() >= w.min_x_m && mean.x() <= w.max_x_m && mean.y() >= w.min_y_m &&
            mean.y() <= w.max_y_m) {
          settings.robot_area_m.include(mean.head<2>());
        }
      }
    }
  }
  return settings;
}

bool pose_ellipsoid(const Scene& scene, const View3dSettings& settings, std::size_t index,
                    Eigen::Vector3d* centre_m, Eigen::Matrix3d* axes_m) {
  if (index >= scene.estimates.size() || !scene.estimates[index].has_pose_cov) return false;
  const Eigen::Matrix3d c =
      drawn_covariance(scene.estimates[index].pose_cov, settings.heading_scale_m_per_rad);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(c);
  if (solver.info() != Eigen::Success) return false;
  Eigen::Matrix3d v = solver.eigenvectors();
  if (v.determinant() < 0) v.col(0) = -v.col(0);  // right-handed: the mesh keeps its winding
  // A flat direction (zero variance) still gets a sliver of thickness, so normals exist.
  const Eigen::Vector3d values =
      solver.eigenvalues().cwiseMax(1e-12 * std::max(1e-300, solver.eigenvalues().maxCoeff()));
  const double k = scene.ellipse_sigma * scene.ellipse_magnification;
  *axes_m = k * v * values.cwiseSqrt().asDiagonal();
  *centre_m = Eigen::Vector3d(scene.estimates[index].pose.x(), scene.estimates[index].pose.y(),
                              settings.ellipsoid_center_height_m);
  return axes_m->allFinite();
}

std::vector<Eigen::Vector3d> pose_ellipsoid_points(const Scene& scene,
                                                   const View3dSettings& settings,
                                                   std::size_t index, int rings) {
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d centre;
  Eigen::Matrix3d a;
  if (!pose_ellipsoid(scene, settings, index, &centre, &a)) return points;
  for (int i = 0; i <= rings; ++i) {
    const double polar = M_PI * i / rings;
    for (int j = 0; j < 2 * rings; ++j) {
      const double azimuth = M_PI * j / rings;
      const Eigen::Vector3d u(std::sin(polar) * std::cos(azimuth),
                              std::sin(polar) * std::sin(azimuth), std::cos(polar));
      points.push_back(centre + a * u);
    }
  }
  return points;
}

}  // namespace slamlab::render
