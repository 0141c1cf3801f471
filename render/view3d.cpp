// The 3-D view, drawn in two layers on one BGRA buffer:
// - the floor and everything flat on it (grid, axes, paths, trajectories, ellipses, sensor
//   disc, rays) with Cairo, through the camera: flat polygons project exactly, Cairo's
//   coverage anti-aliasing is finer than 4x multisampling, and the parts that do not change
//   over a run (floor, grid, planned path) are drawn once and copied for the next frames;
// - the solids (pillars, robots, discs, ellipsoids) with OpenGL into a 4x multisampled
//   framebuffer, resolved by a shader only in the tiles the solids cover, read back with
//   premultiplied alpha and composited over the floor by Cairo in those tiles.
// Then the labels with Cairo. Most of the picture is floor, which llvmpipe would otherwise
// shade and resolve at four samples a pixel (bench/README.md, "3-D view").

#include "render/view3d.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>

#include "render/cairo_util.hpp"
#include "render/gl_context.hpp"
#include "render/gl_objects.hpp"
#include "render/legend.hpp"
#include "render/plot.hpp"
#include "render/style.hpp"

namespace slamlab::render {

namespace {

// ---------------------------------------------------------------- solids on the CPU

struct Vertex {
  float position[3];
  float normal[3];
  float colour[4];  // straight alpha; the shader premultiplies
};

class Mesh {
 public:
  std::vector<Vertex> vertices;
  std::vector<std::size_t> object_starts;  // first vertex of each solid, for its screen box

  void begin_object() { object_starts.push_back(vertices.size()); }
  void clear() {
    vertices.clear();
    object_starts.clear();
  }
  void triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Rgba& colour,
                const Eigen::Vector3d& na, const Eigen::Vector3d& nb, const Eigen::Vector3d& nc) {
    push(a, na, colour);
    push(b, nb, colour);
    push(c, nc, colour);
  }
  // A lit triangle whose winding is made counter-clockwise seen from `outward`, so that
  // back-face culling of translucent solids works whatever order the caller used.
  void facet(const Eigen::Vector3d& a, Eigen::Vector3d b, Eigen::Vector3d c, const Eigen::Vector3d& outward,
             const Rgba& colour, Eigen::Vector3d na, Eigen::Vector3d nb, Eigen::Vector3d nc) {
    if ((b - a).cross(c - a).dot(outward) < 0) {
      std::swap(b, c);
      std::swap(nb, nc);
    }
    triangle(a, b, c, colour, na, nb, nc);
  }

 private:
  void push(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Rgba& c) {
    vertices.push_back({{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())},
                        {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())},
                        {static_cast<float>(c.r), static_cast<float>(c.g), static_cast<float>(c.b), static_cast<float>(c.a)}});
  }
};

Eigen::Vector3d at(const Eigen::Vector2d& p, double z) { return {p.x(), p.y(), z}; }

// A colour seen through alpha over the white floor, as an opaque colour: lines that cross
// (a trajectory over itself, the grid under a path) keep one colour.
Rgba over_floor(const Rgba& c, double alpha) {
  const Rgba& f = colours::kBackground;
  return {c.r * alpha + f.r * (1 - alpha), c.g * alpha + f.g * (1 - alpha), c.b * alpha + f.b * (1 - alpha), 1.0};
}
Rgba with_alpha(const Rgba& c, double alpha) { return {c.r, c.g, c.b, alpha}; }
Rgba darker(const Rgba& c, double f) { return {c.r * f, c.g * f, c.b * f, c.a}; }

std::vector<Eigen::Vector2d> ellipse_outline(const Eigen::Vector2d& c, double a, double b, double angle, int segments) {
  std::vector<Eigen::Vector2d> out;
  const Eigen::Rotation2Dd r(angle);
  for (int i = 0; i < segments; ++i) {
    const double t = 2 * M_PI * i / segments;
    out.push_back(c + r * Eigen::Vector2d(a * std::cos(t), b * std::sin(t)));
  }
  return out;
}

// A vertical cylinder from z0 to z1 with its top cap (the bottom stands on something).
void cylinder(Mesh& m, const Eigen::Vector2d& c, double radius, double z0, double z1, const Rgba& colour,
              int segments = 28, bool bottom = false) {
  m.begin_object();
  for (int i = 0; i < segments; ++i) {
    const double t0 = 2 * M_PI * i / segments, t1 = 2 * M_PI * (i + 1) / segments;
    const Eigen::Vector3d n0(std::cos(t0), std::sin(t0), 0), n1(std::cos(t1), std::sin(t1), 0);
    const Eigen::Vector3d p0 = at(c, z0) + radius * n0, p1 = at(c, z0) + radius * n1;
    const Eigen::Vector3d q0 = at(c, z1) + radius * n0, q1 = at(c, z1) + radius * n1;
    m.facet(p0, p1, q1, n0 + n1, colour, n0, n1, n1);
    m.facet(p0, q1, q0, n0 + n1, colour, n0, n1, n0);
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    m.facet(at(c, z1), q0, q1, up, colour, up, up, up);
    if (bottom) m.facet(at(c, z0), p0, p1, -up, colour, -up, -up, -up);
  }
}

// A box centred at c with half sizes (along heading, across, up), turned by yaw.
void box(Mesh& m, const Eigen::Vector3d& c, const Eigen::Vector3d& half, double yaw, const Rgba& colour) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.begin_object();
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n(axis) = sign;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      Eigen::Vector3d corner[4];
      const int su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3d local = n.cwiseProduct(half);
        local(u) = su[k] * half(u);
        local(v) = sv[k] * half(v);
        corner[k] = c + r * local;
      }
      const Eigen::Vector3d nw = r * n;
      m.facet(corner[0], corner[1], corner[2], nw, colour, nw, nw, nw);
      m.facet(corner[0], corner[2], corner[3], nw, colour, nw, nw, nw);
    }
  }
}

// centre + a * u over the unit sphere; normals by the inverse transpose of a.
void ellipsoid(Mesh& m, const Eigen::Vector3d& centre, const Eigen::Matrix3d& a, const Rgba& colour, int rings = 24) {
  const Eigen::Matrix3d normal_map = a.inverse().transpose();
  m.begin_object();
  auto point = [&](int i, int j, Eigen::Vector3d* p, Eigen::Vector3d* n) {
    const double polar = M_PI * i / rings, azimuth = M_PI * j / rings;
    const Eigen::Vector3d u(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), std::cos(polar));
    *p = centre + a * u;
    *n = (normal_map * u).normalized();
  };
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < 2 * rings; ++j) {
      Eigen::Vector3d p00, p01, p10, p11, n00, n01, n10, n11;
      point(i, j, &p00, &n00);
      point(i, j + 1, &p01, &n01);
      point(i + 1, j, &p10, &n10);
      point(i + 1, j + 1, &p11, &n11);
      const Eigen::Vector3d outward = (p00 + p01 + p10 + p11) / 4 - centre;
      if (i > 0) m.facet(p00, p10, p01, outward, colour, n00, n10, n01);
      if (i + 1 < rings) m.facet(p01, p10, p11, outward, colour, n01, n10, n11);
    }
  }
}

// ---------------------------------------------------------------- the floor with Cairo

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
      screen_.emplace_back(0.5 * (c.x() / c.w() + 1.0) * camera_.width_px, 0.5 * (1.0 - c.y() / c.w()) * camera_.height_px);
    }
    double area = 0;
    for (std::size_t i = 0; i < screen_.size(); ++i) {
      const Eigen::Vector2d& a = screen_[i];
      const Eigen::Vector2d& b = screen_[(i + 1) % screen_.size()];
      area += a.x() * b.y() - b.x() * a.y();
    }
    if (area < 0) std::reverse(screen_.begin(), screen_.end());
    cairo_move_to(cr_, screen_[0].x(), screen_[0].y());
    for (std::size_t i = 1; i < screen_.size(); ++i) cairo_line_to(cr_, screen_[i].x(), screen_[i].y());
    cairo_close_path(cr_);
  }
  void polygon(const std::vector<Eigen::Vector2d>& points) { polygon(points.data(), points.size()); }

  // A floor point to pixels; false if it is not in front of the near plane.
  bool project(const Eigen::Vector2d& p, Eigen::Vector2d* px) const {
    const Eigen::Vector4d v = view_ * Eigen::Vector4d(p.x(), p.y(), 0.0, 1.0);
    if (-v.z() < near_m_) return false;
    const Eigen::Vector4d c = projection_ * v;
    *px = {0.5 * (c.x() / c.w() + 1.0) * camera_.width_px, 0.5 * (1.0 - c.y() / c.w()) * camera_.height_px};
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
    auto normal_of = [](const Eigen::Vector2d& d) { return Eigen::Vector2d(-d.y(), d.x()).normalized(); };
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
      const double area = (q[2] - q[0]).x() * (q[3] - q[1]).y() - (q[2] - q[0]).y() * (q[3] - q[1]).x();
      cairo_move_to(cr_, q[0].x(), q[0].y());
      for (int k : area >= 0 ? std::array<int, 3>{1, 2, 3} : std::array<int, 3>{3, 2, 1}) cairo_line_to(cr_, q[k].x(), q[k].y());
      cairo_close_path(cr_);
    }
  }
  void ribbon(const std::vector<Eigen::Vector2d>& points, double width_m, const Rgba& colour, bool closed = false) {
    ribbon(points, width_m, closed);
    fill(colour);
  }

  void dashed(const std::vector<Eigen::Vector2d>& points, double width_m, double dash_m, double gap_m, const Rgba& colour) {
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
  auto visible = [&](const Eigen::Vector3d& p) { return p.z() > -1 && p.z() < 1 && p.x() > -50 && p.x() < w + 50; };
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
    draw_text(cr, format_tick(x, ticks.step_m), q.x(), q.y(), 0.8 * font, Align::kCenter, VAlign::kTop);
  }
  double widest = 0;
  for (double y : ticks.y_m) widest = std::max(widest, text_width(cr, format_tick(y, ticks.step_m), 0.8 * font));
  for (double y : ticks.y_m) {
    const Eigen::Vector3d p = camera.project({x0, y, 0});
    if (!visible(p)) continue;
    const Eigen::Vector2d q = p.head<2>() + gap * left_out;
    draw_text(cr, format_tick(y, ticks.step_m), q.x(), q.y(), 0.8 * font, Align::kRight, VAlign::kMiddle);
  }
  {
    const Eigen::Vector3d px = camera.project({0.5 * (x0 + x1), y0, 0});
    const Eigen::Vector2d qx = px.head<2>() + (gap + 1.0 * font + 0.4 * font) * near_out;
    if (visible(px)) draw_text(cr, "x [m]", qx.x(), qx.y(), 0.9 * font, Align::kCenter, VAlign::kTop);
    const Eigen::Vector3d py = camera.project({x0, 0.5 * (y0 + y1), 0});
    const Eigen::Vector2d qy = py.head<2>() + (2 * gap + widest) * left_out;
    if (visible(py)) draw_text(cr, "y [m]", qy.x(), qy.y(), 0.9 * font, Align::kRight, VAlign::kMiddle);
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
  for (double x = f.x0 + f.step; x < f.x1 - 1e-9; x += f.step) paint.ribbon({{x, f.y0}, {x, f.y1}}, 0.6 * lw);
  for (double y = f.y0 + f.step; y < f.y1 - 1e-9; y += f.step) paint.ribbon({{f.x0, y}, {f.x1, y}}, 0.6 * lw);
  paint.fill(colours::kGrid);
  paint.ribbon({{f.x0, f.y0}, {f.x1, f.y0}, {f.x1, f.y1}, {f.x0, f.y1}}, 0.9 * lw, over_floor(colours::kInk, 0.55), true);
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
    for (const Eigen::Vector2d& w : scene.waypoints_m) paint.polygon(ellipse_outline(w, r, r, 0, 24));
    paint.fill(colours::kBackground);
    for (const Eigen::Vector2d& w : scene.waypoints_m) paint.ribbon(ellipse_outline(w, r, r, 0, 24), 0.8 * lw, true);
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
    const std::vector<Eigen::Vector2d> outline =
        ellipse_outline(scene.true_pose.head<2>(), scene.sensor_range_m, scene.sensor_range_m, 0, 96);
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
    for (const SceneLandmarkEstimate& l : e.landmarks) paint.ellipse(l.ellipse, e.colour, 0.10, 0.8 * lw);
  }
  if (scene.has_truth) paint.ribbon(scene.true_trajectory_m, 1.3 * lw, over_floor(colours::kTruth, 0.85));
  for (const SceneEstimate& e : scene.estimates) paint.ribbon(e.trajectory_m, 1.3 * lw, over_floor(e.colour, 0.95));
  for (const SceneEstimate& e : scene.estimates) {
    if (e.has_pose_ellipse) paint.ellipse(e.pose_ellipse, e.colour, 0.14, 0.9 * lw);
  }
}

// The static part depends on the camera, the size and these (constant over a run).
struct StaticKey {
  int width_px = 0, height_px = 0;
  Eigen::Matrix4d view = Eigen::Matrix4d::Zero(), projection = Eigen::Matrix4d::Zero();
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0, span_m = 0, robot_radius_m = 0;
  std::vector<Eigen::Vector2d> waypoints_m;
  bool operator==(const StaticKey& o) const {
    return width_px == o.width_px && height_px == o.height_px && view == o.view && projection == o.projection &&
           x0 == o.x0 && x1 == o.x1 && y0 == o.y0 && y1 == o.y1 && span_m == o.span_m &&
           robot_radius_m == o.robot_radius_m && waypoints_m == o.waypoints_m;
  }
};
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

// What OpenGL draws: opaque solids, then translucent ones.
struct Geometry {
  Mesh solids;       // opaque, depth tested
  Mesh discs;        // translucent flat discs: blended, depth tested, not written, front faces
  Mesh translucent;  // blended, depth tested, not written; back faces then front faces
};

// Segments of a circle of radius_m around `centre` that keep the polygon within a third of
// a pixel of the circle on screen: a far pillar needs 12, a near ellipsoid 40. Fewer
// triangles are what makes llvmpipe faster here (bench/README.md, "3-D view").
int segments_for(const Camera3d& camera, const Eigen::Vector3d& centre, double radius_m, int lo, int hi) {
  const double depth = -(camera.view * centre.homogeneous()).z();
  if (!(depth > 0)) return hi;
  const double radius_px = radius_m * camera.projection(1, 1) * 0.5 * camera.height_px / depth;
  const double tolerance_px = 1.0 / 3.0;
  if (!(radius_px > tolerance_px)) return lo;
  const double n = std::ceil(M_PI / std::acos(1.0 - tolerance_px / radius_px));
  return static_cast<int>(std::clamp(n, static_cast<double>(lo), static_cast<double>(hi)));
}

// A robot as a short cylinder; `scale` sets its radius and height apart from the other
// robot's, so that two robots at about the same pose show both tops instead of fighting
// over the same depth.
void robot(Geometry& g, const Camera3d& camera, const Pose2& pose, const View3dSizes& s, double radius_scale,
           double height_scale, const Rgba& body, const Rgba& marker) {
  const Eigen::Vector2d c = pose.head<2>();
  const double radius = radius_scale * s.robot_radius_m, height = height_scale * s.robot_height_m;
  cylinder(g.solids, c, radius, 0.0, height, body, segments_for(camera, at(c, height), radius, 12, 40));
  // Heading marker: a bar across the top from the centre beyond the rim (as the 2-D
  // heading line), in a colour that stands out from both body and floor.
  const double length = 1.75 * s.robot_radius_m, thick = 0.34 * s.robot_radius_m;
  const Eigen::Vector2d d(std::cos(pose.z()), std::sin(pose.z()));
  box(g.solids, at(c + d * length / 2, height + 0.12 * thick), Eigen::Vector3d(length / 2, thick / 2, 0.25 * thick), pose.z(),
      marker);
}

// Fills g (its vectors keep their capacity from frame to frame: no allocation, no page
// faults in the steady state).
void build(const Scene& scene, const View3dSettings& settings, const Camera3d& camera, Geometry& g) {
  const View3dSizes s = view3d_sizes(scene);
  g.solids.clear();
  g.discs.clear();
  g.translucent.clear();

  // Solids: pillars, robots, stems and true-pose markers.
  for (const Landmark& l : scene.true_landmarks) {
    const Eigen::Vector2d c(l.x_m, l.y_m);
    cylinder(g.solids, c, s.pillar_radius_m, 0.0, s.pillar_height_m, colours::kLandmark,
             segments_for(camera, at(c, s.pillar_height_m), s.pillar_radius_m, 12, 40));
  }
  // The true robot wider and lower, the estimate inside it and taller (as the 2-D frames
  // draw a hollow true robot around the filled estimate).
  if (scene.has_truth) robot(g, camera, scene.true_pose, s, 1.0, 0.8, colours::kTruth, Rgba::hex(0xf5f5f5));
  for (std::size_t i = 0; i < scene.estimates.size(); ++i) {
    const SceneEstimate& e = scene.estimates[i];
    if (e.trajectory_m.empty()) continue;
    const Rgba body = e.diverged ? colours::kDiverged : e.colour;
    robot(g, camera, e.pose, s, 0.8, 1.0, body, Rgba::hex(0xf5f5f5));
    Eigen::Vector3d centre;
    Eigen::Matrix3d axes;
    if (!pose_ellipsoid(scene, settings, i, &centre, &axes)) continue;
    // The stem marks the estimated heading's level (zero of the heading axis).
    cylinder(g.solids, e.pose.head<2>(), 0.07 * s.robot_radius_m, s.robot_height_m, centre.z(), darker(body, 0.8), 8);
    const double r = 0.16 * s.robot_radius_m;
    const Eigen::Matrix3d dot = Eigen::Matrix3d::Identity() * r;
    const int dot_rings = std::max(4, segments_for(camera, centre, r, 8, 24) / 2);
    ellipsoid(g.solids, centre, dot, darker(body, 0.8), dot_rings);
    if (scene.has_truth) {
      // The true pose in the same (x, y, heading) space: inside the ellipsoid when the
      // filter's uncertainty covers its error.
      const double dh = std::remainder(scene.true_pose.z() - e.pose.z(), 2 * M_PI);
      const Eigen::Vector3d truth(scene.true_pose.x(), scene.true_pose.y(),
                                  centre.z() + dh * settings.heading_scale_m_per_rad);
      ellipsoid(g.solids, truth, Eigen::Matrix3d::Identity() * 1.6 * r, colours::kTruth,
                std::max(4, segments_for(camera, truth, 1.6 * r, 8, 24) / 2));
    }
  }
  // Translucent: estimated landmarks as discs, then the ellipsoids.
  for (const SceneEstimate& e : scene.estimates) {
    for (const SceneLandmarkEstimate& l : e.landmarks) {
      // Front faces only, as opaque as the top and bottom faces of the 0.6 disc drawn before
      // (1 - 0.4^2): the same look at half the triangles.
      cylinder(g.discs, l.mean_m, s.landmark_disc_radius_m, 0.0, s.landmark_disc_height_m, with_alpha(e.colour, 0.84),
               segments_for(camera, at(l.mean_m, s.landmark_disc_height_m), s.landmark_disc_radius_m, 12, 40), true);
    }
  }
  for (std::size_t i = 0; i < scene.estimates.size(); ++i) {
    Eigen::Vector3d centre;
    Eigen::Matrix3d axes;
    if (scene.estimates[i].trajectory_m.empty() || !pose_ellipsoid(scene, settings, i, &centre, &axes)) continue;
    // Rings around the largest semi-axis: half the segments of a circle that size.
    const double largest_m = std::max({axes.col(0).norm(), axes.col(1).norm(), axes.col(2).norm()});
    const int rings = (segments_for(camera, centre, largest_m, 12, 64) + 1) / 2;
    ellipsoid(g.translucent, centre, axes, with_alpha(scene.estimates[i].colour, 0.32), rings);
  }
}

// Which parts of the picture the solids may touch: their projected bounding boxes, rounded
// out to 16-pixel tiles and merged into rectangles (runs of tiles, stacked when equal).
struct TileRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

class Coverage {
 public:
  static constexpr int kTile = 16;

  void reset(int width_px, int height_px) {
    width_ = width_px;
    height_ = height_px;
    columns_ = (width_px + kTile - 1) / kTile;
    rows_ = (height_px + kTile - 1) / kTile;
    tiles_.assign(static_cast<std::size_t>(columns_ * rows_), 0);
  }
  void add(const Mesh& mesh, const Eigen::Matrix4f& view_projection) {
    for (std::size_t o = 0; o < mesh.object_starts.size(); ++o) {
      const std::size_t begin = mesh.object_starts[o];
      const std::size_t end = o + 1 < mesh.object_starts.size() ? mesh.object_starts[o + 1] : mesh.vertices.size();
      float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
      bool behind = false;
      for (std::size_t i = begin; i < end; ++i) {
        const float* p = mesh.vertices[i].position;
        const Eigen::Vector4f c = view_projection * Eigen::Vector4f(p[0], p[1], p[2], 1.0f);
        if (c.w() <= 1e-6f) {
          behind = true;
          break;
        }
        const float x = 0.5f * (c.x() / c.w() + 1.0f) * static_cast<float>(width_);
        const float y = 0.5f * (1.0f - c.y() / c.w()) * static_cast<float>(height_);
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
      if (behind) {  // a solid reaching behind the camera: anywhere
        x0 = y0 = -1e30f;
        x1 = y1 = 1e30f;
      }
      if (end > begin) mark(x0 - 2, y0 - 2, x1 + 2, y1 + 2);
    }
  }
  // The covered tiles as rectangles in pixels, clipped to the picture.
  void rectangles(std::vector<TileRect>* out) {
    out->clear();
    open_.clear();
    for (int r = 0; r < rows_; ++r) {
      next_open_.clear();
      const int y0 = r * kTile, y1 = std::min(height_, (r + 1) * kTile);
      for (int c = 0; c < columns_;) {
        if (!tiles_[static_cast<std::size_t>(r * columns_ + c)]) {
          ++c;
          continue;
        }
        int e = c;
        while (e < columns_ && tiles_[static_cast<std::size_t>(r * columns_ + e)]) ++e;
        const int x0 = c * kTile, x1 = std::min(width_, e * kTile);
        std::size_t index = out->size();
        for (std::size_t i : open_) {  // the same run in the row above grows down
          if ((*out)[i].x0 == x0 && (*out)[i].x1 == x1) index = i;
        }
        if (index == out->size()) out->push_back({x0, y0, x1, y1});
        (*out)[index].y1 = y1;
        next_open_.push_back(index);
        c = e;
      }
      open_.swap(next_open_);
    }
  }

 private:
  void mark(float x0, float y0, float x1, float y1) {
    if (x1 < 0 || y1 < 0 || x0 >= static_cast<float>(width_) || y0 >= static_cast<float>(height_)) return;
    const int c0 = std::max(0, static_cast<int>(x0) / kTile), c1 = std::min(columns_ - 1, static_cast<int>(std::min(x1, 1e8f)) / kTile);
    const int r0 = std::max(0, static_cast<int>(y0) / kTile), r1 = std::min(rows_ - 1, static_cast<int>(std::min(y1, 1e8f)) / kTile);
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) tiles_[static_cast<std::size_t>(r * columns_ + c)] = 1;
    }
  }
  int width_ = 0, height_ = 0, columns_ = 0, rows_ = 0;
  std::vector<unsigned char> tiles_;
  std::vector<std::size_t> open_, next_open_;
};

// ---------------------------------------------------------------- shaders

const char* kVertexShader = R"GLSL(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_colour;
uniform mat4 u_view_projection;
out vec3 v_normal;
out vec4 v_colour;
void main() {
  gl_Position = u_view_projection * vec4(a_position, 1.0);
  v_normal = a_normal;
  v_colour = a_colour;
}
)GLSL";

// Lambert with a strong ambient term and no highlights: a face lit from above keeps about
// the 2-D colour, sides darken by at most 40%, so colours stay recognisable. Premultiplied
// alpha, so that the resolved layer composites over the floor with Cairo's OVER.
const char* kFragmentShader = R"GLSL(#version 330 core
in vec3 v_normal;
in vec4 v_colour;
uniform vec3 u_light;
out vec4 o_colour;
void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  float shade = 0.42 + 0.62 * max(dot(n, u_light), 0.0);
  o_colour = vec4(min(v_colour.rgb * shade, vec3(1.0)) * v_colour.a, v_colour.a);
}
)GLSL";

// The resolve: one quad per covered rectangle, each pixel the mean of its samples.
const char* kResolveVertexShader = R"GLSL(#version 330 core
layout(location = 0) in vec2 a_pixel;
uniform vec2 u_size;
void main() { gl_Position = vec4(2.0 * a_pixel / u_size - 1.0, 0.0, 1.0); }
)GLSL";

// SAMPLES is defined in front of this when built: a constant loop unrolls (a uniform loop
// made the resolve twice as slow on llvmpipe).
const char* kResolveFragmentShader = R"GLSL(
uniform sampler2DMS u_colour;
out vec4 o_colour;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 sum = vec4(0.0);
  for (int i = 0; i < SAMPLES; ++i) sum += texelFetch(u_colour, p, i);
  o_colour = sum / float(SAMPLES);
}
)GLSL";

// ---------------------------------------------------------------- labels with Cairo

// Text with a light halo, so that it reads over pillars and sky alike: the glyphs drawn at
// eight offsets in the background colour, then on top. (Stroking the glyph outlines looks
// the same and cost 0.1 ms a label, too much for 64 landmark ids a frame.)
void halo_text(cairo_t* cr, const std::string& text, double x, double y, double size_px, const Rgba& colour,
               bool bold = false) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size_px);
  const double r = std::max(1.0, 0.11 * size_px);
  set_colour(cr, colours::kBackground);
  for (int i = 0; i < 8; ++i) {
    const double a = M_PI / 4 * i;
    cairo_move_to(cr, x + r * std::cos(a), y + r * std::sin(a));
    cairo_show_text(cr, text.c_str());
  }
  set_colour(cr, colour);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, text.c_str());
  cairo_new_path(cr);
}

std::string sigma_label(double sigma) {
  char text[64];
  if (std::abs(sigma - std::round(sigma)) < 1e-9) std::snprintf(text, sizeof text, "%d\u03c3", static_cast<int>(std::lround(sigma)));
  else std::snprintf(text, sizeof text, "%g\u03c3", sigma);
  return text;
}

void draw_labels(cairo_t* cr, const Scene& scene, const View3dSettings& settings, const Camera3d& camera) {
  const View3dFloor floor = view3d_floor(scene);
  const double w = camera.width_px;
  const double font = view3d_font_px(camera.height_px);
  auto visible = [&](const Eigen::Vector3d& p) { return p.z() > -1 && p.z() < 1 && p.x() > -50 && p.x() < w + 50; };

  // Landmark ids beside the pillar tops (not over them: the top keeps the pillar's colour).
  for (const Landmark& l : scene.true_landmarks) {
    const Eigen::Vector3d p = camera.project(pillar_top_m(scene, l));
    if (!visible(p)) continue;
    halo_text(cr, std::to_string(l.id), p.x() + 0.45 * font, p.y() - 0.35 * font, 0.9 * font, Rgba::hex(0x1b5e20), true);
  }

  // Title and time.
  halo_text(cr, scene.title, 1.1 * font, 1.0 * font + 1.1 * font, 1.35 * font, colours::kInk, true);
  {
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    const double width = text_width(cr, scene.subtitle, 1.05 * font);
    halo_text(cr, scene.subtitle, w - 1.0 * font - width, 1.0 * font + 1.05 * font, 1.05 * font, Rgba::hex(0x444444));
  }

  // Legend on the right, with the heading scale.
  const std::vector<LegendEntry> entries = scene_legend(scene, ViewKind::k3d);
  const bool any_ellipsoid = any_pose_ellipsoid(scene);
  const double lf = 0.9 * font;
  const double right = w - 1.0 * font, top = 3.4 * font;
  draw_legend(cr, entries, right, top, lf);
  // Facts under the legend, right-aligned to it.
  std::vector<std::pair<std::string, Rgba>> lines;
  lines.push_back({"ellipses, ellipsoid: " + sigma_label(scene.ellipse_sigma), colours::kInk});
  if (any_ellipsoid) {
    char text[128];
    const double k = settings.heading_scale_m_per_rad;
    std::snprintf(text, sizeof text, "height = heading at %s m/rad", format_tick(k, k / 10).c_str());
    lines.push_back({text, colours::kInk});
    // One grid cell of height in radians and degrees, to read the ellipsoid off.
    const double rad = floor.grid_step_m / k;
    std::snprintf(text, sizeof text, "(%g m = %.3g rad = %.3g\u00b0)", floor.grid_step_m, rad, rad * 180 / M_PI);
    lines.push_back({text, Rgba::hex(0x555555)});
  }
  if (std::abs(scene.ellipse_magnification - 1.0) > 1e-12) {
    char text[96];
    std::snprintf(text, sizeof text, "ellipses magnified \u00d7%g", scene.ellipse_magnification);
    lines.push_back({text, colours::kDiverged});
  }
  for (const std::string& l : scene.info_lines) lines.push_back({l, colours::kInk});
  for (const SceneEstimate& e : scene.estimates) {
    if (!e.status_text.empty()) lines.push_back({e.filter + " " + e.status_text.substr(0, 40), colours::kDiverged});
  }
  double widest = 0;
  for (const auto& [text, colour] : lines) widest = std::max(widest, text_width(cr, text, lf));
  double y = top + 1.2 * lf + 1.45 * lf * static_cast<double>(entries.size()) + 1.6 * font;
  const double x = right - widest;
  cairo_rectangle(cr, x - 0.6 * lf, y - 1.3 * lf, widest + 1.2 * lf, 1.5 * lf * static_cast<double>(lines.size()) + 0.6 * lf);
  set_colour(cr, colours::kBackground, 0.85);
  cairo_fill(cr);
  for (const auto& [text, colour] : lines) {
    set_colour(cr, colour);
    draw_text(cr, text, x, y, lf, Align::kLeft, VAlign::kBaseline, colour.r > 0.7 && colour.g < 0.3);
    y += 1.5 * lf;
  }
}

// One output size: the frame (BGRA, Cairo RGB24), the solids' layer read back from GL
// (premultiplied BGRA, Cairo ARGB32), the static floor kept for the next frame, and the
// framebuffers.
struct Target {
  int width_px = 0, height_px = 0, samples = 0;
  std::vector<unsigned char> pixels, layer_pixels, static_pixels;
  SurfacePtr surface, layer;  // after the pixels: they point into them, so they go first
  StaticKey static_key;
  bool has_static = false;
  // Framebuffers of the sizes the solids' bounding box was rounded up to, the last used
  // first: clearing 4 samples of colour and depth costs in proportion to the area.
  std::vector<gl::FrameTargets> framebuffers;
};

// The solids' part of the picture, rounded out to 128 pixels (so that a few framebuffer
// sizes serve a run) and kept inside it.
struct Crop {
  int x0 = 0, y0 = 0, width_px = 0, height_px = 0;
};
Crop crop_for(const std::vector<TileRect>& rects, int width_px, int height_px) {
  int x0 = width_px, y0 = height_px, x1 = 0, y1 = 0;
  for (const TileRect& r : rects) {
    x0 = std::min(x0, r.x0);
    y0 = std::min(y0, r.y0);
    x1 = std::max(x1, r.x1);
    y1 = std::max(y1, r.y1);
  }
  Crop c;
  c.width_px = std::min(width_px, (x1 - x0 + 127) / 128 * 128);
  c.height_px = std::min(height_px, (y1 - y0 + 127) / 128 * 128);
  c.x0 = std::min(x0, width_px - c.width_px);
  c.y0 = std::min(y0, height_px - c.height_px);
  return c;
}

gl::FrameTargets* framebuffers_for(Target& target, const Crop& crop, std::string* error) {
  std::vector<gl::FrameTargets>& list = target.framebuffers;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (list[i].width_px == crop.width_px && list[i].height_px == crop.height_px) {
      std::rotate(list.begin(), list.begin() + static_cast<std::ptrdiff_t>(i), list.begin() + static_cast<std::ptrdiff_t>(i) + 1);
      return &list.front();
    }
  }
  gl::FrameTargets made;
  if (!gl::make_frame_targets(crop.width_px, crop.height_px, target.samples, &made, error)) return nullptr;
  if (list.size() >= 2) list.pop_back();  // two are plenty: a run's box grows slowly
  list.insert(list.begin(), std::move(made));
  return &list.front();
}

void upload_uniform(GLint location, const Eigen::Matrix4d& m) {
  const Eigen::Matrix4f f = m.cast<float>();
  glUniformMatrix4fv(location, 1, GL_FALSE, f.data());  // Eigen is column-major, as GL
}

double seconds_since(std::chrono::steady_clock::time_point* t) {
  const auto now = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(now - *t).count();
  *t = now;
  return s;
}

}  // namespace

// ---------------------------------------------------------------- the renderer

struct View3dRenderer::Impl {
  // Declaration order is destruction order reversed: the context outlives every GL name.
  std::unique_ptr<gl::Context> context;
  gl::Program program, resolve_program;
  gl::VertexArray vertex_array, resolve_array;
  gl::Buffer vertex_buffer, resolve_buffer;
  GLint view_projection_location = -1, light_location = -1;
  GLint resolve_size_location = -1, resolve_colour_location = -1;
  int resolve_samples = 0;  // what resolve_program was built for
  std::vector<std::unique_ptr<Target>> targets;
  Target* current = nullptr;
  Geometry geometry;
  Coverage coverage;
  std::vector<TileRect> rects;
  std::vector<Vertex> upload;
  std::vector<float> rect_vertices;
  std::size_t buffer_capacity = 0, resolve_capacity = 0;  // what the GL buffers hold
  View3dTimings timings;

  ~Impl() {
    std::string ignored;
    if (context) context->make_current(&ignored);
    targets.clear();
    resolve_buffer.reset();
    vertex_buffer.reset();
    resolve_array.reset();
    vertex_array.reset();
    resolve_program.reset();
    program.reset();
  }
};

View3dRenderer::View3dRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
View3dRenderer::~View3dRenderer() = default;

std::unique_ptr<View3dRenderer> View3dRenderer::create(std::string* error) {
  auto impl = std::make_unique<Impl>();
  impl->context = gl::Context::create(error);
  if (!impl->context) return nullptr;
  if (!impl->context->make_current(error)) return nullptr;
  impl->program = gl::build_program(kVertexShader, kFragmentShader, error);
  if (!impl->program) return nullptr;
  impl->view_projection_location = glGetUniformLocation(impl->program.get(), "u_view_projection");
  impl->light_location = glGetUniformLocation(impl->program.get(), "u_light");

  impl->vertex_array = gl::make_vertex_array();
  impl->vertex_buffer = gl::make_buffer();
  glBindVertexArray(impl->vertex_array.get());
  glBindBuffer(GL_ARRAY_BUFFER, impl->vertex_buffer.get());
  const auto stride = static_cast<GLsizei>(sizeof(Vertex));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(offsetof(Vertex, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(offsetof(Vertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(offsetof(Vertex, colour)));

  impl->resolve_array = gl::make_vertex_array();
  impl->resolve_buffer = gl::make_buffer();
  glBindVertexArray(impl->resolve_array.get());
  glBindBuffer(GL_ARRAY_BUFFER, impl->resolve_buffer.get());
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
  glBindVertexArray(0);
  const std::string errors = gl::take_errors();
  if (!errors.empty()) {
    *error = "OpenGL set-up of the 3-D view failed: " + errors;
    return nullptr;
  }
  return std::unique_ptr<View3dRenderer>(new View3dRenderer(std::move(impl)));
}

std::string View3dRenderer::description() const { return impl_->context->description(); }

cairo_surface_t* View3dRenderer::image() const { return impl_->current ? impl_->current->surface.get() : nullptr; }

const View3dTimings& View3dRenderer::timings() const { return impl_->timings; }

namespace {

// Draws the solids into the multisampled framebuffer, resolves the covered rectangles and
// reads those rows back into the layer. Rows come back top first: the projection is
// flipped upside down (and the front faces with it), so GL's bottom row is the picture's top.
bool draw_solids(View3dRenderer::Impl& s, Target& target, const Camera3d& camera, std::string* error) {
  const Geometry& g = s.geometry;
  s.upload.clear();
  s.upload.insert(s.upload.end(), g.solids.vertices.begin(), g.solids.vertices.end());
  s.upload.insert(s.upload.end(), g.discs.vertices.begin(), g.discs.vertices.end());
  s.upload.insert(s.upload.end(), g.translucent.vertices.begin(), g.translucent.vertices.end());
  const auto solid_count = static_cast<GLsizei>(g.solids.vertices.size());
  const auto disc_count = static_cast<GLsizei>(g.discs.vertices.size());
  const auto translucent_count = static_cast<GLsizei>(g.translucent.vertices.size());
  const Crop crop = crop_for(s.rects, target.width_px, target.height_px);
  gl::FrameTargets* fb = framebuffers_for(target, crop, error);
  if (fb == nullptr) {
    *error = "3-D view: " + *error;
    return false;
  }

  glBindFramebuffer(GL_FRAMEBUFFER, fb->framebuffer.get());
  glViewport(0, 0, crop.width_px, crop.height_px);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(s.program.get());
  // Picture rows upside down (GL's first row is then the picture's top), then the crop:
  // clip x and y mapped so that the crop's pixels fill the framebuffer.
  Eigen::Matrix4d to_crop = Eigen::Matrix4d::Identity();
  const double sx = static_cast<double>(target.width_px) / crop.width_px;
  const double sy = static_cast<double>(target.height_px) / crop.height_px;
  to_crop(0, 0) = sx;
  to_crop(0, 3) = sx - 1.0 - 2.0 * crop.x0 / crop.width_px;
  to_crop(1, 1) = -sy;
  to_crop(1, 3) = sy - 1.0 - 2.0 * crop.y0 / crop.height_px;
  upload_uniform(s.view_projection_location, to_crop * camera.projection * camera.view);
  glFrontFace(GL_CW);  // the flip mirrors every triangle
  const Eigen::Vector3f light = Eigen::Vector3f(0.3f, -0.5f, 1.0f).normalized();
  glUniform3f(s.light_location, light.x(), light.y(), light.z());
  glBindVertexArray(s.vertex_array.get());
  glBindBuffer(GL_ARRAY_BUFFER, s.vertex_buffer.get());
  // Storage is reallocated only when the frame outgrows it.
  if (s.upload.size() > s.buffer_capacity) {
    s.buffer_capacity = s.upload.size() + s.upload.size() / 2;
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(s.buffer_capacity * sizeof(Vertex)), nullptr, GL_DYNAMIC_DRAW);
  }
  glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(s.upload.size() * sizeof(Vertex)), s.upload.data());

  // 1. Opaque solids, their back faces culled: every solid is closed, or open only at a
  // bottom that stands on the floor or inside another solid, and the camera is above.
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glDrawArrays(GL_TRIANGLES, 0, solid_count);
  glDisable(GL_CULL_FACE);
  // 2. Translucent discs (front faces), then translucent solids: inside faces first, then
  // the outside, without writing depth.
  if (disc_count + translucent_count > 0) {
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glDrawArrays(GL_TRIANGLES, solid_count, disc_count);
    if (translucent_count > 0) {
      glCullFace(GL_FRONT);
      glDrawArrays(GL_TRIANGLES, solid_count + disc_count, translucent_count);
      glCullFace(GL_BACK);
      glDrawArrays(GL_TRIANGLES, solid_count + disc_count, translucent_count);
    }
    glDisable(GL_CULL_FACE);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  glDisable(GL_DEPTH_TEST);
  glFrontFace(GL_CCW);

  // 3. Resolve the covered rectangles: two triangles each, in the crop's pixels.
  s.rect_vertices.clear();
  int row0 = target.height_px, row1 = 0;
  for (const TileRect& r : s.rects) {
    const float x0 = static_cast<float>(r.x0 - crop.x0), x1 = static_cast<float>(r.x1 - crop.x0);
    const float y0 = static_cast<float>(r.y0 - crop.y0), y1 = static_cast<float>(r.y1 - crop.y0);
    const float quad[12] = {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1};
    s.rect_vertices.insert(s.rect_vertices.end(), quad, quad + 12);
    row0 = std::min(row0, r.y0);
    row1 = std::max(row1, r.y1);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, fb->resolved_framebuffer.get());
  if (s.resolve_samples != fb->samples) {
    const std::string source = "#version 330 core\n#define SAMPLES " + std::to_string(fb->samples) + kResolveFragmentShader;
    s.resolve_program = gl::build_program(kResolveVertexShader, source.c_str(), error);
    if (!s.resolve_program) return false;
    s.resolve_samples = fb->samples;
    s.resolve_size_location = glGetUniformLocation(s.resolve_program.get(), "u_size");
    s.resolve_colour_location = glGetUniformLocation(s.resolve_program.get(), "u_colour");
  }
  glUseProgram(s.resolve_program.get());
  glUniform2f(s.resolve_size_location, static_cast<float>(crop.width_px), static_cast<float>(crop.height_px));
  glUniform1i(s.resolve_colour_location, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, fb->colour.get());
  glBindVertexArray(s.resolve_array.get());
  glBindBuffer(GL_ARRAY_BUFFER, s.resolve_buffer.get());
  if (s.rect_vertices.size() > s.resolve_capacity) {
    s.resolve_capacity = s.rect_vertices.size() + s.rect_vertices.size() / 2;
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(s.resolve_capacity * sizeof(float)), nullptr, GL_DYNAMIC_DRAW);
  }
  glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(s.rect_vertices.size() * sizeof(float)), s.rect_vertices.data());
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(s.rect_vertices.size() / 2));
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, 0);
  glBindVertexArray(0);

  // 4. Read the rows back (glReadPixels waits for the drawing to finish).
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fb->resolved_framebuffer.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glPixelStorei(GL_PACK_ROW_LENGTH, target.width_px);  // into the picture-wide layer
  if (row1 > row0) {
    const std::size_t at = (static_cast<std::size_t>(row0) * static_cast<std::size_t>(target.width_px) +
                            static_cast<std::size_t>(crop.x0)) * 4;
    glReadPixels(0, row0 - crop.y0, crop.width_px, row1 - row0, GL_BGRA, GL_UNSIGNED_BYTE, target.layer_pixels.data() + at);
  }
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  const std::string errors = gl::take_errors();
  if (!errors.empty()) {
    *error = "3-D view: drawing failed: " + errors;
    return false;
  }
  return true;
}

}  // namespace

bool View3dRenderer::render(const Scene& scene, const View3dSettings& settings, int width_px, int height_px,
                            std::string* error) {
  Impl& s = *impl_;
  s.current = nullptr;
  s.timings = View3dTimings{};
  auto clock = std::chrono::steady_clock::now();
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192) {
    *error = "3-D view: image size " + std::to_string(width_px) + "x" + std::to_string(height_px) + " out of range";
    return false;
  }
  if (!s.context->is_current() && !s.context->make_current(error)) return false;
  Target* target = nullptr;
  for (const auto& t : s.targets) {
    if (t->width_px == width_px && t->height_px == height_px && t->samples == settings.samples) target = t.get();
  }
  if (target == nullptr) {
    auto t = std::make_unique<Target>();
    t->width_px = width_px;
    t->height_px = height_px;
    t->samples = settings.samples;
    const int stride = cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, width_px);
    if (stride != 4 * width_px) {  // glReadPixels rows are exactly 4 * width bytes
      *error = "3-D view: Cairo stride differs from the GL row length";
      return false;
    }
    const std::size_t bytes = static_cast<std::size_t>(stride) * static_cast<std::size_t>(height_px);
    t->pixels.assign(bytes, 0);
    t->layer_pixels.assign(bytes, 0);
    t->surface.reset(cairo_image_surface_create_for_data(t->pixels.data(), CAIRO_FORMAT_RGB24, width_px, height_px, stride));
    t->layer.reset(cairo_image_surface_create_for_data(t->layer_pixels.data(), CAIRO_FORMAT_ARGB32, width_px, height_px, stride));
    if (!surface_ok(t->surface.get(), error) || !surface_ok(t->layer.get(), error)) return false;
    // The whole picture's framebuffers first: a sample count the driver lacks fails here.
    t->framebuffers.emplace_back();
    if (!gl::make_frame_targets(width_px, height_px, settings.samples, &t->framebuffers.back(), error)) {
      *error = "3-D view: " + *error;
      return false;
    }
    target = t.get();
    s.targets.push_back(std::move(t));
  }

  const Camera3d camera = view3d_camera(scene, settings, width_px, height_px);
  Geometry& g = s.geometry;
  build(scene, settings, camera, g);
  Eigen::Matrix4f view_projection = (camera.projection * camera.view).cast<float>();
  s.coverage.reset(width_px, height_px);
  s.coverage.add(g.solids, view_projection);
  s.coverage.add(g.discs, view_projection);
  s.coverage.add(g.translucent, view_projection);
  s.coverage.rectangles(&s.rects);
  s.timings.geometry_s = seconds_since(&clock);

  // The floor, its unchanging part copied when the last frame had the same.
  cairo_surface_t* frame = target->surface.get();
  const StaticKey key = static_key(scene, camera);
  cairo_surface_flush(frame);
  if (target->has_static && target->static_key == key) {
    std::memcpy(target->pixels.data(), target->static_pixels.data(), target->pixels.size());
    cairo_surface_mark_dirty(frame);
  } else {
    ContextPtr cr = make_context(frame);
    draw_floor_static(cr.get(), scene, camera);
    cr.reset();
    cairo_surface_flush(frame);
    target->static_pixels = target->pixels;
    target->static_key = key;
    target->has_static = true;
  }
  {
    ContextPtr cr = make_context(frame);
    draw_floor_dynamic(cr.get(), scene, camera);
  }
  s.timings.floor_s = seconds_since(&clock);

  // The solids, over the floor where they are.
  if (!s.rects.empty()) {
    if (!draw_solids(s, *target, camera, error)) return false;
    s.timings.solids_s = seconds_since(&clock);
    cairo_surface_mark_dirty(target->layer.get());
    ContextPtr cr = make_context(frame);
    for (const TileRect& r : s.rects) cairo_rectangle(cr.get(), r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0);
    cairo_set_source_surface(cr.get(), target->layer.get(), 0, 0);
    cairo_fill(cr.get());
    s.timings.composite_s = seconds_since(&clock);
  }

  // Labels.
  {
    ContextPtr cr = make_context(frame);
    cairo_set_line_cap(cr.get(), CAIRO_LINE_CAP_ROUND);
    draw_labels(cr.get(), scene, settings, camera);
  }
  cairo_surface_flush(frame);
  if (!surface_ok(frame, error)) return false;
  s.timings.labels_s = seconds_since(&clock);
  s.current = target;
  return true;
}

}  // namespace slamlab::render
