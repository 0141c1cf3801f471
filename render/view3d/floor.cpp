#include "render/view3d/floor.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "render/cairo_util.hpp"
#include "render/plot.hpp"
#include "render/style.hpp"
#include "render/view3d/mesh.hpp"

namespace slamlab::render::v3d {

// Paints flat shapes on the floor (z = 0) through the camera: each polygon is clipped at
// the near plane, projected and added to the path counter-clockwise on screen, so that a
// path of many overlapping pieces fills as their union (no darker joints).
class FloorPainter {
 public:
  FloorPainter(cairo_t* cr, const Camera3d& camera) : cr_(cr), camera_(camera) {
    const Eigen::Matrix4d& p = camera.projection;
    near_m_ = 1.0001 * p(2, 3) / (p(2, 2) - 1.0);
    view_ = camera.view;
    projection_ = camera.projection;
  }

  void polygon(const Eigen::Vector2d* points, std::size_t n) {
    in_.clear();
    bool all_in_front = true;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector4d v = view_ * Eigen::Vector4d(points[i].x(), points[i].y(), 0.0, 1.0);
      in_.push_back(v.head<3>());
      all_in_front = all_in_front && -v.z() >= near_m_;
    }
    const std::vector<Eigen::Vector3d>* kept = &in_;
    if (!all_in_front) {
      clipped_.clear();  // Sutherland-Hodgman against the near plane
      for (std::size_t i = 0; i < in_.size(); ++i) {
        const Eigen::Vector3d& a = in_[i];
        const Eigen::Vector3d& b = in_[(i + 1) % in_.size()];
        const double da = -a.z() - near_m_, db = -b.z() - near_m_;
        if (da >= 0) clipped_.push_back(a);
        if ((da >= 0) != (db >= 0)) clipped_.push_back(a + (b - a) * (da / (da - db)));
      }
      kept = &clipped_;
    }
    if (kept->size() < 3) return;
    screen_.clear();
    for (const Eigen::Vector3d& v : *kept) {
      const Eigen::Vector4d c = projection_ * Eigen::Vector4d(v.x(), v.y(), v.z(), 1.0);
      screen_.emplace_back(0.5 * (c.x() / c.w() + 1.0) * camera_.width_px,
                           0.5 * (1.0 - c.y() / c.w()) * camera_.height_px);
    }
    double area = 0;
    for (std::size_t i = 0; i < screen_.size(); ++i) {
      const Eigen::Vector2d& a = screen_[i];
      const Eigen::Vector2d& b = screen_[(i + 1) % screen_.size()];
      area += a.x() * b.y() - b.x() * a.y();
    }
    if (area < 0) std::reverse(screen_.begin(), screen_.end());
    cairo_move_to(cr_, screen_[0].x(), screen_[0].y());
    for (std::size_t i = 1; i < screen_.size(); ++i)
      cairo_line_to(cr_, screen_[i].x(), screen_[i].y());
    cairo_close_path(cr_);
  }
  void polygon(const std::vector<Eigen::Vector2d>& points) {
    polygon(points.data(), points.size());
  }

  // A floor point to pixels; false if it is not in front of the near plane.
  bool project(const Eigen::Vector2d& p, Eigen::Vector2d* px) const {
    const Eigen::Vector4d v = view_ * Eigen::Vector4d(p.x(), p.y(), 0.0, 1.0);
    if (-v.z() < near_m_) return false;
    const Eigen::Vector4d c = projection_ * v;
    *px = {0.5 * (c.x() / c.w() + 1.0) * camera_.width_px,
           0.5 * (1.0 - c.y() / c.w()) * camera_.height_px};
    return true;
  }

  void fill(const Rgba& colour) {
    set_colour(cr_, colour, colour.a);
    cairo_fill(cr_);
  }

  // A band of width_m along a polyline with mitred joins (limited, so hairpins stay
  // bounded), added to the path segment by segment.
  void ribbon(const std::vector<Eigen::Vector2d>& points_in, double width_m, bool closed = false) {
    std::vector<Eigen::Vector2d>& p = band_points_;
    p.clear();
    // Points closer than half the width to the last kept one change nothing one can see
    // (a trajectory has one per step): skipped, but the end is kept.
    const double min_step_m = 0.5 * width_m;
    for (std::size_t i = 0; i < points_in.size(); ++i) {
      const Eigen::Vector2d& q = points_in[i];
      if (!q.allFinite()) continue;
      const double gap_m = p.empty() ? 1e300 : (q - p.back()).norm();
      if (gap_m > min_step_m || (i + 1 == points_in.size() && gap_m > 1e-9)) p.push_back(q);
    }
    if (closed && p.size() > 2 && (p.front() - p.back()).norm() < 1e-9) p.pop_back();
    const std::size_t n = p.size();
    if (n < 2) return;
    const double h = 0.5 * width_m;
    auto normal_of = [](const Eigen::Vector2d& d) {
      return Eigen::Vector2d(-d.y(), d.x()).normalized();
    };
    left_.resize(n);
    right_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const bool has_prev = closed || i > 0, has_next = closed || i + 1 < n;
      const Eigen::Vector2d prev = p[(i + n - 1) % n], next = p[(i + 1) % n];
      Eigen::Vector2d nrm;
      double scale = 1.0;
      if (has_prev && has_next) {
        const Eigen::Vector2d n0 = normal_of(p[i] - prev), n1 = normal_of(next - p[i]);
        const Eigen::Vector2d sum = n0 + n1;
        nrm = sum.norm() > 1e-6 ? sum.normalized() : n1;
        scale = 1.0 / std::max(0.35, nrm.dot(n1));
      } else {
        nrm = has_next ? normal_of(next - p[i]) : normal_of(p[i] - prev);
      }
      left_[i] = p[i] + nrm * h * scale;
      right_[i] = p[i] - nrm * h * scale;
    }
    const std::size_t segments = closed ? n : n - 1;
    // Usually all of it is in front of the camera: each point projected once.
    bool in_front = true;
    left_px_.resize(n);
    right_px_.resize(n);
    for (std::size_t i = 0; i < n && in_front; ++i) {
      in_front = project(left_[i], &left_px_[i]) && project(right_[i], &right_px_[i]);
    }
    for (std::size_t i = 0; i < segments; ++i) {
      const std::size_t j = (i + 1) % n;
      if (!in_front) {
        const Eigen::Vector2d quad[4] = {left_[i], right_[i], right_[j], left_[j]};
        polygon(quad, 4);
        continue;
      }
      const Eigen::Vector2d q[4] = {left_px_[i], right_px_[i], right_px_[j], left_px_[j]};
      const double area =
          (q[2] - q[0]).x() * (q[3] - q[1]).y() - (q[2] - q[0]).y() * (q[3] - q[1]).x();
      cairo_move_to(cr_, q[0].x(), q[0].y());
      for (int k : area >= 0 ? std::array<int, 3>{1, 2, 3} : std::array<int, 3>{3, 2, 1})
        cairo_line_to(cr_, q[k].x(), q[k].y());
      cairo_close_path(cr_);
    }
  }
  void ribbon(const std::vector<Eigen::Vector2d>& points, double width_m, const Rgba& colour,
              bool closed = false) {
    ribbon(points, width_m, closed);
    fill(colour);
  }

  void dashed(const std::vector<Eigen::Vector2d>& points, double width_m, double dash_m,
              double gap_m, const Rgba& colour) {
    double phase = 0.0;  // distance into the current dash+gap period
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      const Eigen::Vector2d a = points[i], b = points[i + 1];
      const double length = (b - a).norm();
      if (!(length > 0)) continue;
      const Eigen::Vector2d d = (b - a) / length;
      double s = 0.0;
      while (s < length) {
        const bool in_dash = phase < dash_m;
        const double left = in_dash ? dash_m - phase : dash_m + gap_m - phase;
        const double step = std::min(left, length - s);
        if (in_dash) ribbon({a + d * s, a + d * (s + step)}, width_m);
        s += step;
        phase += step;
        if (phase >= dash_m + gap_m - 1e-12) phase = 0.0;
      }
    }
    fill(colour);
  }

  void ellipse(const Ellipse& e, const Rgba& colour, double fill_alpha, double line_width_m) {
    const double a = std::max(e.semi_major_m, 1e-4), b = std::max(e.semi_minor_m, 1e-4);
    const std::vector<Eigen::Vector2d> outline = ellipse_outline(e.center_m, a, b, e.angle_rad, 64);
    polygon(outline);
    fill(with_alpha(colour, fill_alpha));
    ribbon(outline, line_width_m, over_floor(colour, 0.9), true);
  }

 private:
  cairo_t* cr_;
  const Camera3d& camera_;
  Eigen::Matrix4d view_, projection_;
  double near_m_ = 0;
  std::vector<Eigen::Vector3d> in_, clipped_;
  std::vector<Eigen::Vector2d> screen_, band_points_, left_, right_, left_px_, right_px_;
};

struct FloorBox {
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1, step = 1;
};
FloorBox floor_box(const Scene& scene) {
  const View3dFloor f = view3d_floor(scene);
  return {f.min_x_m, f.max_x_m, f.min_y_m, f.max_y_m, f.grid_step_m};
}

const Rgba kSky = Rgba::hex(0xe8ecf1);  // beyond the floor: a quiet blue-grey

// Tick labels outside the near (south) and left (west) edges of the floor, a gap away from
// them on screen, as view3d_camera leaves room for. They lie on the floor: solids standing
// in front may hide them.
void draw_floor_labels(cairo_t* cr, const Scene& scene, const Camera3d& camera) {
  const View3dFloor floor = view3d_floor(scene);
  const View3dTicks ticks = view3d_ticks(floor);
  const double w = camera.width_px;
  const double font = view3d_font_px(camera.height_px);
  auto visible = [&](const Eigen::Vector3d& p) {
    return p.z() > -1 && p.z() < 1 && p.x() > -50 && p.x() < w + 50;
  };
  auto screen = [&](double x, double y) { return camera.project({x, y, 0}).head<2>().eval(); };
  // Tick labels outside the near (south) and left (west) edges, a gap away from them on
  // screen, as view3d_camera leaves room for.
  const double x0 = floor.min_x_m, x1 = floor.max_x_m, y0 = floor.min_y_m, y1 = floor.max_y_m;
  const Eigen::Vector2d centre = screen(0.5 * (x0 + x1), 0.5 * (y0 + y1));
  auto outward = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    Eigen::Vector2d n(b.y() - a.y(), a.x() - b.x());
    n.normalize();
    return n.dot(0.5 * (a + b) - centre) < 0 ? (-n).eval() : n;
  };
  const Eigen::Vector2d near_out = outward(screen(x0, y0), screen(x1, y0));
  const Eigen::Vector2d left_out = outward(screen(x0, y0), screen(x0, y1));
  const double gap = 0.6 * font;
  set_colour(cr, colours::kInk);
  for (double x : ticks.x_m) {
    const Eigen::Vector3d p = camera.project({x, y0, 0});
    if (!visible(p)) continue;
    const Eigen::Vector2d q = p.head<2>() + gap * near_out;
    draw_text(cr, format_tick(x, ticks.step_m), q.x(), q.y(), 0.8 * font, Align::kCenter,
              VAlign::kTop);
  }
  double widest = 0;
  for (double y : ticks.y_m)
    widest = std::max(widest, text_width(cr, format_tick(y, ticks.step_m), 0.8 * font));
  for (double y : ticks.y_m) {
    const Eigen::Vector3d p = camera.project({x0, y, 0});
    if (!visible(p)) continue;
    const Eigen::Vector2d q = p.head<2>() + gap * left_out;
    draw_text(cr, format_tick(y, ticks.step_m), q.x(), q.y(), 0.8 * font, Align::kRight,
              VAlign::kMiddle);
  }
  {
    const Eigen::Vector3d px = camera.project({0.5 * (x0 + x1), y0, 0});
    const Eigen::Vector2d qx = px.head<2>() + (gap + 1.0 * font + 0.4 * font) * near_out;
    if (visible(px))
      draw_text(cr, "x [m]", qx.x(), qx.y(), 0.9 * font, Align::kCenter, VAlign::kTop);
    const Eigen::Vector3d py = camera.project({x0, 0.5 * (y0 + y1), 0});
    const Eigen::Vector2d qy = py.head<2>() + (2 * gap + widest) * left_out;
    if (visible(py))
      draw_text(cr, "y [m]", qy.x(), qy.y(), 0.9 * font, Align::kRight, VAlign::kMiddle);
  }
}

// What does not change over a run with a fixed camera: sky, floor, grid, axes, planned
// path, tick labels.
void draw_floor_static(cairo_t* cr, const Scene& scene, const Camera3d& camera) {
  const View3dSizes s = view3d_sizes(scene);
  const FloorBox f = floor_box(scene);
  const double lw = s.line_width_m;
  set_colour(cr, kSky);
  cairo_paint(cr);
  FloorPainter paint(cr, camera);
  const Eigen::Vector2d floor[4] = {{f.x0, f.y0}, {f.x1, f.y0}, {f.x1, f.y1}, {f.x0, f.y1}};
  paint.polygon(floor, 4);
  paint.fill(colours::kBackground);
  for (double x = f.x0 + f.step; x < f.x1 - 1e-9; x += f.step)
    paint.ribbon({{x, f.y0}, {x, f.y1}}, 0.6 * lw);
  for (double y = f.y0 + f.step; y < f.y1 - 1e-9; y += f.step)
    paint.ribbon({{f.x0, y}, {f.x1, y}}, 0.6 * lw);
  paint.fill(colours::kGrid);
  paint.ribbon({{f.x0, f.y0}, {f.x1, f.y0}, {f.x1, f.y1}, {f.x0, f.y1}}, 0.9 * lw,
               over_floor(colours::kInk, 0.55), true);
  // Axes through the origin, where the floor has it.
  if (f.x0 < 0 && f.x1 > 0 && f.y0 < 0 && f.y1 > 0) {
    paint.ribbon({{f.x0, 0}, {f.x1, 0}}, 1.1 * lw);
    paint.ribbon({{0, f.y0}, {0, f.y1}}, 1.1 * lw);
    paint.fill(over_floor(colours::kInk, 0.7));
  }
  // Planned path, dashed, with its waypoints.
  if (!scene.waypoints_m.empty()) {
    paint.dashed(scene.waypoints_m, lw, 0.022 * s.span_m, 0.015 * s.span_m, colours::kPlanned);
    const double r = 0.45 * s.robot_radius_m;
    for (const Eigen::Vector2d& w : scene.waypoints_m)
      paint.polygon(ellipse_outline(w, r, r, 0, 24));
    paint.fill(colours::kBackground);
    for (const Eigen::Vector2d& w : scene.waypoints_m)
      paint.ribbon(ellipse_outline(w, r, r, 0, 24), 0.8 * lw, true);
    paint.fill(colours::kPlanned);
  }
  draw_floor_labels(cr, scene, camera);
}

// What changes from frame to frame: the sensor, rays, ellipses and trajectories.
void draw_floor_dynamic(cairo_t* cr, const Scene& scene, const Camera3d& camera) {
  const View3dSizes s = view3d_sizes(scene);
  const double lw = s.line_width_m;
  FloorPainter paint(cr, camera);
  if (scene.show_sensor && scene.has_truth && scene.sensor_range_m > 0) {
    const std::vector<Eigen::Vector2d> outline = ellipse_outline(
        scene.true_pose.head<2>(), scene.sensor_range_m, scene.sensor_range_m, 0, 96);
    paint.polygon(outline);
    paint.fill(with_alpha(colours::kSensor, 0.10));
    paint.ribbon(outline, 0.9 * lw, over_floor(colours::kSensor, 0.75), true);
  }
  if (scene.show_rays) {
    for (std::size_t i = 0; i < scene.ray_origin_m.size() && i < scene.ray_end_m.size(); ++i) {
      paint.ribbon({scene.ray_origin_m[i], scene.ray_end_m[i]}, 0.8 * lw);
    }
    paint.fill(over_floor(colours::kRay, 0.9));
  }
  // Landmark ellipses under the trajectories, the pose ellipse (the ellipsoid's shadow) on top.
  for (const SceneEstimate& e : scene.estimates) {
    for (const SceneLandmarkEstimate& l : e.landmarks)
      paint.ellipse(l.ellipse, e.colour, 0.10, 0.8 * lw);
  }
  // Tentative landmarks (outside the state): a small hollow ring flat on the floor, no disc
  // and no ellipse, as in the 2-D frames.
  const double ring_m = 0.45 * s.landmark_disc_radius_m;
  for (const SceneEstimate& e : scene.estimates) {
    if (e.provisional_m.empty()) continue;
    for (const Eigen::Vector2d& t : e.provisional_m)
      paint.ribbon(ellipse_outline(t, ring_m, ring_m, 0, 20), 0.9 * lw, true);
    paint.fill(over_floor(e.colour, 0.95));
  }
  if (scene.has_truth)
    paint.ribbon(scene.true_trajectory_m, 1.3 * lw, over_floor(colours::kTruth, 0.85));
  for (const SceneEstimate& e : scene.estimates)
    paint.ribbon(e.trajectory_m, 1.3 * lw, over_floor(e.colour, 0.95));
  for (const SceneEstimate& e : scene.estimates) {
    if (e.has_pose_ellipse) paint.ellipse(e.pose_ellipse, e.colour, 0.14, 0.9 * lw);
  }
}

StaticKey static_key(const Scene& scene, const Camera3d& camera) {
  StaticKey k;
  const FloorBox f = floor_box(scene);
  const View3dSizes s = view3d_sizes(scene);
  k.width_px = camera.width_px;
  k.height_px = camera.height_px;
  k.view = camera.view;
  k.projection = camera.projection;
  k.x0 = f.x0;
  k.x1 = f.x1;
  k.y0 = f.y0;
  k.y1 = f.y1;
  k.span_m = s.span_m;
  k.robot_radius_m = s.robot_radius_m;
  k.waypoints_m = scene.waypoints_m;
  return k;
}

}  // namespace slamlab::render::v3d
