// The camera of the 3-D view: a pinhole looking from the south-south-west, fitted to what a
// run shows (fixed) or to the robot's surroundings (follow), clear of the legend.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "render/plot.hpp"
#include "render/view3d.hpp"

namespace slamlab::render {

namespace {

Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                        const Eigen::Vector3d& up) {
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

// A point the camera must show, with room in pixels around its projection for a label.
struct FramePoint {
  Eigen::Vector3d p;
  double left_px = 0, right_px = 0, up_px = 0, down_px = 0;
};

// A rectangle in pixels (y down).
struct PixelBox {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

Camera3d make_camera(const Eigen::Vector3d& target, const Eigen::Vector3d& direction,
                     double distance_m, double near_m, double far_m, int width_px, int height_px) {
  Camera3d camera;
  camera.width_px = width_px;
  camera.height_px = height_px;
  camera.target_m = target;
  camera.eye_m = target + distance_m * direction;
  camera.view = look_at(camera.eye_m, target, Eigen::Vector3d::UnitZ());
  camera.projection =
      perspective(kFovyRad, static_cast<double>(width_px) / height_px, near_m, far_m);
  return camera;
}

// The camera looking along -direction whose picture of the points (with their label room)
// fits `box` as large as possible, centred in it. In the camera's rotated frame a point p
// sits at R p - (a, b, c + d) for target offsets a, b (sideways, up) and distance d, so
// each trial is a few flops per point: the search bisects d and re-centres (a, b).
struct Fit {
  Camera3d camera;
  double distance_m = 0;
  std::vector<Eigen::Vector2d> hull_px;  // convex hull of the points with their label room
};

std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// Whether a convex polygon and a rectangle overlap (separating axes).
bool overlaps(const std::vector<Eigen::Vector2d>& hull, const PixelBox& r) {
  if (hull.empty()) return false;
  Eigen::Vector2d lo = hull[0], hi = hull[0];
  for (const Eigen::Vector2d& q : hull) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  if (hi.x() <= r.x0 || lo.x() >= r.x1 || hi.y() <= r.y0 || lo.y() >= r.y1) return false;
  const Eigen::Vector2d corners[4] = {{r.x0, r.y0}, {r.x1, r.y0}, {r.x1, r.y1}, {r.x0, r.y1}};
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d a = hull[i], b = hull[(i + 1) % hull.size()];
    const Eigen::Vector2d n(b.y() - a.y(), a.x() - b.x());  // outward for a counter-clockwise hull
    double polygon_max = -1e300, rect_min = 1e300;
    for (const Eigen::Vector2d& q : hull) polygon_max = std::max(polygon_max, n.dot(q - a));
    for (const Eigen::Vector2d& c : corners) rect_min = std::min(rect_min, n.dot(c - a));
    if (rect_min >= polygon_max - 1e-9) return false;
  }
  return true;
}

Fit fit_camera(const std::vector<FramePoint>& points, const Eigen::Vector3d& direction,
               int width_px, int height_px, const PixelBox& box) {
  const Eigen::Matrix3d rotation =
      look_at(direction, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()).topLeftCorner<3, 3>();
  const double w = width_px, h = height_px, aspect = w / h, focal = 1.0 / std::tan(kFovyRad / 2);
  std::vector<Eigen::Vector3d> rotated;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const FramePoint& p : points) {
    rotated.push_back(rotation * p.p);
    mean += rotated.back();
  }
  mean /= static_cast<double>(points.size());
  double radius = 1e-3;
  for (const Eigen::Vector3d& r : rotated) radius = std::max(radius, (r - mean).norm());
  // Pixel bounds of everything at offsets (a, b) and distance d; false if a point is behind.
  auto bounds = [&](double a, double b, double d, PixelBox* out) {
    out->x0 = out->y0 = 1e300;
    out->x1 = out->y1 = -1e300;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double depth = d + mean.z() - rotated[i].z();
      if (depth <= 1e-6 * radius) return false;
      const double x = 0.5 * w * (1 + focal / aspect * (rotated[i].x() - a) / depth);
      const double y = 0.5 * h * (1 - focal * (rotated[i].y() - b) / depth);
      out->x0 = std::min(out->x0, x - points[i].left_px);
      out->x1 = std::max(out->x1, x + points[i].right_px);
      out->y0 = std::min(out->y0, y - points[i].up_px);
      out->y1 = std::max(out->y1, y + points[i].down_px);
    }
    return true;
  };
  double a = mean.x(), b = mean.y(), distance = 3 * radius;
  for (int round = 0; round < 4; ++round) {
    double near_d = 1e-3 * radius, far_d = 1e3 * radius;
    for (int i = 0; i < 44; ++i) {
      const double d = 0.5 * (near_d + far_d);
      PixelBox r;
      const bool fits =
          bounds(a, b, d, &r) && r.x1 - r.x0 <= box.x1 - box.x0 && r.y1 - r.y0 <= box.y1 - box.y0;
      (fits ? far_d : near_d) = d;
    }
    distance = far_d;
    PixelBox r;
    if (!bounds(a, b, distance, &r)) break;
    // Shift the picture's centre onto the box's: a pixel is about depth * 2 / (focal * h) metres
    // there.
    const double metres_per_px = 2 * distance / (focal * h);
    a += (0.5 * (r.x0 + r.x1) - 0.5 * (box.x0 + box.x1)) * metres_per_px;
    b -= (0.5 * (r.y0 + r.y1) - 0.5 * (box.y0 + box.y1)) * metres_per_px;
  }
  Fit fit;
  fit.distance_m = distance;
  const Eigen::Vector3d target = rotation.transpose() * Eigen::Vector3d(a, b, mean.z());
  // Depth range: everything framed, and the floor well beyond it.
  fit.camera = make_camera(target, direction, distance, 0.02 * distance, distance + 60 * radius,
                           width_px, height_px);
  std::vector<Eigen::Vector2d> corners;
  for (const FramePoint& p : points) {
    const Eigen::Vector3d q = fit.camera.project(p.p);
    corners.emplace_back(q.x() - p.left_px, q.y() - p.up_px);
    corners.emplace_back(q.x() + p.right_px, q.y() - p.up_px);
    corners.emplace_back(q.x() + p.right_px, q.y() + p.down_px);
    corners.emplace_back(q.x() - p.left_px, q.y() + p.down_px);
  }
  fit.hull_px = convex_hull(corners);
  return fit;
}

// Where the legend and the facts under it go (draw_labels): the top right corner, as large
// as the most it may hold in this scene, so that the framing does not change with it.
PixelBox legend_box(const Scene& scene, int width_px, int height_px) {
  const double font = view3d_font_px(height_px), lf = 0.9 * font;
  const double estimates = static_cast<double>(std::max<std::size_t>(1, scene.estimates.size()));
  const double entries =
      7 + estimates;  // planned, truth, estimates, pillar, disc, sensor, ray, ellipsoid, true pose
  const double lines = 4 + static_cast<double>(scene.info_lines.size()) + estimates;
  PixelBox box;
  box.x1 = width_px - 1.0 * font;
  box.x0 = box.x1 - 19.0 * lf;
  box.y0 = 3.4 * font;
  box.y1 = box.y0 + 1.2 * lf + 1.45 * lf * entries + 1.6 * font + 1.5 * lf * lines;
  return box;
}

}  // namespace

Eigen::Vector3d Camera3d::project(const Eigen::Vector3d& world_m) const {
  const Eigen::Vector4d clip = projection * view * world_m.homogeneous();
  if (clip.w() <= 1e-12) return {0.0, 0.0, 2.0};
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  return {0.5 * (ndc.x() + 1.0) * width_px, 0.5 * (1.0 - ndc.y()) * height_px, ndc.z()};
}

Camera3d view3d_camera(const Scene& scene, const View3dSettings& settings, int width_px,
                       int height_px) {
  const View3dSizes sizes = view3d_sizes(scene);
  // From the south-south-west, 40 degrees above the floor: x runs left to right, y away.
  const double elevation = 40.0 * M_PI / 180.0;
  const Eigen::Vector2d horizontal = Eigen::Vector2d(-0.42, -1.0).normalized();
  const Eigen::Vector3d direction(std::cos(elevation) * horizontal.x(),
                                  std::cos(elevation) * horizontal.y(), std::sin(elevation));
  const double font = view3d_font_px(height_px);
  const PixelBox legend = legend_box(scene, width_px, height_px);
  // Below the title line, half a letter from the other edges.
  const PixelBox frame{0.5 * font, 2.9 * font, width_px - 0.5 * font, height_px - 0.5 * font};
  std::vector<FramePoint> points;
  if (settings.camera == CameraMode::kFollow) {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    if (scene.has_truth)
      centre = scene.true_pose.head<2>();
    else if (!scene.estimates.empty())
      centre = scene.estimates.front().pose.head<2>();
    const double radius =
        std::clamp(scene.sensor_range_m > 0 ? 1.25 * scene.sensor_range_m : 0.25 * sizes.span_m,
                   0.12 * sizes.span_m, 0.5 * sizes.span_m);
    for (int i = 0; i < 16; ++i) {
      const double a = 2 * M_PI * i / 16;
      const Eigen::Vector2d p = centre + radius * Eigen::Vector2d(std::cos(a), std::sin(a));
      points.push_back({{p.x(), p.y(), 0.0}});
    }
    const double top_m = std::max(sizes.pillar_height_m, settings.ellipsoid_center_height_m * 1.3);
    points.push_back({{centre.x(), centre.y(), top_m}});
    // The surroundings move under the legend: keep the robot's circle left of it.
    PixelBox box = frame;
    box.x1 = legend.x0 - 0.5 * font;
    return fit_camera(points, direction, width_px, height_px, box).camera;
  }

  // The floor with room for the tick labels (draw_labels puts them there), the pillar tops
  // with their ids, and the ellipsoids' height over where the robot drives.
  const View3dFloor f = view3d_floor(scene);
  const View3dTicks ticks = view3d_ticks(f);
  std::size_t widest_y = 1;
  for (double y : ticks.y_m) widest_y = std::max(widest_y, format_tick(y, ticks.step_m).size());
  const double digit_px = 0.62 * 0.8 * font;  // DejaVu Sans digits are about 0.62 em wide
  const double tick_width = static_cast<double>(widest_y) * digit_px, tick_height = 1.0 * font;
  const double gap = 0.6 * font, name_width = 2.8 * 0.9 * font;
  const double x0 = f.min_x_m, x1 = f.max_x_m, y0 = f.min_y_m, y1 = f.max_y_m;
  points.push_back({{x0, y0, 0}, gap + tick_width, 0, 0, gap + tick_height});
  points.push_back({{x1, y0, 0}, 0, 0.5 * digit_px * 5, 0, gap + tick_height});
  points.push_back(
      {{0.5 * (x0 + x1), y0, 0}, 0, 0, 0, gap + tick_height + 0.4 * font + 1.1 * font});
  points.push_back({{x0, y1, 0}, gap + tick_width, 0, 0.6 * font, 0});
  points.push_back({{x1, y1, 0}});
  points.push_back({{x0, 0.5 * (y0 + y1), 0}, 2 * gap + tick_width + name_width, 0, 0, 0});
  // Pillar tops: a perspective view keeps convexity, so only the corners of the landmarks'
  // convex hull can be outermost (each given room for the longest id).
  std::vector<Eigen::Vector2d> landmarks;
  std::size_t id_digits = 1;
  for (const Landmark& l : scene.true_landmarks) {
    landmarks.emplace_back(l.x_m, l.y_m);
    id_digits = std::max(id_digits, std::to_string(l.id).size());
  }
  const double id_width = 0.45 * font + 0.62 * 0.9 * font * static_cast<double>(id_digits);
  for (const Eigen::Vector2d& l : convex_hull(landmarks)) {
    points.push_back({{l.x(), l.y(), sizes.pillar_height_m}, 0.3 * font, id_width, 1.3 * font, 0});
  }
  const WorldBounds& area = settings.robot_area_m;
  if (!area.empty && settings.ellipsoid_top_m > 0) {
    for (double x : {area.min_x_m, area.max_x_m}) {
      for (double y : {area.min_y_m, area.max_y_m})
        points.push_back({{x, y, settings.ellipsoid_top_m}});
    }
  }
  // The legend sits in the top right corner. Try the picture left of it, then boxes ever
  // wider (reaching under it) and lower (their top down to its bottom): the largest picture
  // that misses the legend wins.
  const PixelBox keep_clear{legend.x0 - 0.5 * font, legend.y0 - 0.5 * font, legend.x1 + 0.5 * font,
                            legend.y1 + 0.5 * font};
  std::vector<PixelBox> boxes;
  for (int i = 0; i <= 6; ++i) {
    for (int j = 0; j <= 4; ++j) {
      PixelBox b = frame;
      b.x1 = keep_clear.x0 + (frame.x1 - keep_clear.x0) * i / 6.0;
      b.y0 = frame.y0 + std::max(0.0, keep_clear.y1 - frame.y0) * j / 4.0;
      if (b.y1 - b.y0 > 0.3 * height_px) boxes.push_back(b);
      if (i == 0) break;  // left of the legend, lowering the top only loses room
    }
  }
  Fit best;
  bool found = false;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    Fit fit = fit_camera(points, direction, width_px, height_px, boxes[i]);
    const bool clear = i == 0 || !overlaps(fit.hull_px, keep_clear);
    if (clear && (!found || fit.distance_m < best.distance_m)) {
      best = std::move(fit);
      found = true;
    }
  }
  return best.camera;
}

}  // namespace slamlab::render
