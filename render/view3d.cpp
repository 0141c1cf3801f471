// The OpenGL side of the 3-D view: triangles built on the CPU each frame (a few thousand),
// drawn in four passes into a 4x multisampled framebuffer, resolved into the BGRA buffer,
// then labelled with Cairo on that same buffer.

#include "render/view3d.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>

#include "render/cairo_util.hpp"
#include "render/gl_context.hpp"
#include "render/gl_objects.hpp"
#include "render/plot.hpp"
#include "render/style.hpp"

namespace slamlab::render {

namespace {

// ---------------------------------------------------------------- geometry on the CPU

struct Vertex {
  float position[3];
  float normal[3];  // zero: unlit (floor markings keep their exact 2-D colours)
  float colour[4];
};

class Mesh {
 public:
  std::vector<Vertex> vertices;

  void triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Rgba& colour,
                const Eigen::Vector3d& na = Eigen::Vector3d::Zero(), const Eigen::Vector3d& nb = Eigen::Vector3d::Zero(),
                const Eigen::Vector3d& nc = Eigen::Vector3d::Zero()) {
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
  void flat_quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d,
                 const Rgba& colour) {  // unlit, a-b-c-d around
    triangle(a, b, c, colour);
    triangle(a, c, d, colour);
  }

 private:
  void push(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Rgba& c) {
    vertices.push_back({{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())},
                        {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())},
                        {static_cast<float>(c.r), static_cast<float>(c.g), static_cast<float>(c.b), static_cast<float>(c.a)}});
  }
};

Eigen::Vector3d at(const Eigen::Vector2d& p, double z) { return {p.x(), p.y(), z}; }

// A colour seen through alpha over the white floor, as an opaque colour: floor markings
// overlap at joints and would darken there if blended.
Rgba over_floor(const Rgba& c, double alpha) {
  const Rgba& f = colours::kBackground;
  return {c.r * alpha + f.r * (1 - alpha), c.g * alpha + f.g * (1 - alpha), c.b * alpha + f.b * (1 - alpha), 1.0};
}
Rgba with_alpha(const Rgba& c, double alpha) { return {c.r, c.g, c.b, alpha}; }
Rgba darker(const Rgba& c, double f) { return {c.r * f, c.g * f, c.b * f, c.a}; }

// A flat polyline on the floor with mitred joins (limited, so hairpins stay bounded).
void ribbon(Mesh& m, const std::vector<Eigen::Vector2d>& points_in, double width_m, const Rgba& colour, bool closed = false) {
  std::vector<Eigen::Vector2d> p;
  for (const Eigen::Vector2d& q : points_in) {
    if (q.allFinite() && (p.empty() || (q - p.back()).norm() > 1e-9)) p.push_back(q);
  }
  if (closed && p.size() > 2 && (p.front() - p.back()).norm() < 1e-9) p.pop_back();
  const std::size_t n = p.size();
  if (n < 2) return;
  const double h = 0.5 * width_m;
  auto normal_of = [](const Eigen::Vector2d& d) { return Eigen::Vector2d(-d.y(), d.x()).normalized(); };
  std::vector<Eigen::Vector2d> left(n), right(n);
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
    left[i] = p[i] + nrm * h * scale;
    right[i] = p[i] - nrm * h * scale;
  }
  const std::size_t segments = closed ? n : n - 1;
  for (std::size_t i = 0; i < segments; ++i) {
    const std::size_t j = (i + 1) % n;
    m.flat_quad(at(left[i], 0), at(right[i], 0), at(right[j], 0), at(left[j], 0), colour);
  }
}

void dashed(Mesh& m, const std::vector<Eigen::Vector2d>& points, double width_m, double dash_m, double gap_m,
            const Rgba& colour) {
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
      if (in_dash) ribbon(m, {a + d * s, a + d * (s + step)}, width_m, colour);
      s += step;
      phase += step;
      if (phase >= dash_m + gap_m - 1e-12) phase = 0.0;
    }
  }
}

std::vector<Eigen::Vector2d> ellipse_outline(const Eigen::Vector2d& c, double a, double b, double angle, int segments) {
  std::vector<Eigen::Vector2d> out;
  const Eigen::Rotation2Dd r(angle);
  for (int i = 0; i < segments; ++i) {
    const double t = 2 * M_PI * i / segments;
    out.push_back(c + r * Eigen::Vector2d(a * std::cos(t), b * std::sin(t)));
  }
  return out;
}

void fan(Mesh& m, const Eigen::Vector2d& centre, const std::vector<Eigen::Vector2d>& outline, const Rgba& colour) {
  for (std::size_t i = 0; i < outline.size(); ++i) {
    m.triangle(at(centre, 0), at(outline[i], 0), at(outline[(i + 1) % outline.size()], 0), colour);
  }
}

void floor_ellipse(Mesh& m, const Ellipse& e, const Rgba& colour, double fill_alpha, double line_width_m) {
  const double a = std::max(e.semi_major_m, 1e-4), b = std::max(e.semi_minor_m, 1e-4);
  const std::vector<Eigen::Vector2d> outline = ellipse_outline(e.center_m, a, b, e.angle_rad, 64);
  fan(m, e.center_m, outline, with_alpha(colour, fill_alpha));
  ribbon(m, outline, line_width_m, over_floor(colour, 0.9), true);
}

// A vertical cylinder from z0 to z1 with its top cap (the bottom stands on something).
void cylinder(Mesh& m, const Eigen::Vector2d& c, double radius, double z0, double z1, const Rgba& colour,
              int segments = 28, bool bottom = false) {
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

struct FloorBox {
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1, step = 1;
};
FloorBox floor_box(const Scene& scene, const View3dSizes&) {
  const View3dFloor f = view3d_floor(scene);
  return {f.min_x_m, f.max_x_m, f.min_y_m, f.max_y_m, f.grid_step_m};
}

// What the four passes draw, and in which order.
struct Geometry {
  Mesh floor;        // opaque, writes depth, no test: the ground everything stands on
  Mesh markings;     // on the floor, painter's order, blended, no depth
  Mesh solids;       // opaque, depth tested
  Mesh translucent;  // blended, depth tested, not written; back faces then front faces
};

void robot(Geometry& g, const Pose2& pose, const View3dSizes& s, const Rgba& body, const Rgba& marker) {
  const Eigen::Vector2d c = pose.head<2>();
  cylinder(g.solids, c, s.robot_radius_m, 0.0, s.robot_height_m, body, 32);
  // Heading marker: a bar across the top from the centre beyond the rim (as the 2-D
  // heading line), in a colour that stands out from both body and floor.
  const double length = 1.75 * s.robot_radius_m, thick = 0.34 * s.robot_radius_m;
  const Eigen::Vector2d d(std::cos(pose.z()), std::sin(pose.z()));
  box(g.solids, at(c + d * length / 2, s.robot_height_m + 0.12 * thick),
      Eigen::Vector3d(length / 2, thick / 2, 0.25 * thick), pose.z(), marker);
}

// Fills g (its vectors keep their capacity from frame to frame: no allocation, no page
// faults in the steady state).
void build(const Scene3d& scene3d, const View3dSettings& settings, Geometry& g) {
  const Scene& scene = scene3d.scene;
  const View3dSizes s = view3d_sizes(scene);
  const FloorBox f = floor_box(scene, s);
  const double lw = s.line_width_m;
  for (Mesh* m : {&g.floor, &g.markings, &g.solids, &g.translucent}) m->vertices.clear();

  // Floor and grid.
  g.floor.flat_quad({f.x0, f.y0, 0}, {f.x1, f.y0, 0}, {f.x1, f.y1, 0}, {f.x0, f.y1, 0}, colours::kBackground);
  Mesh& mk = g.markings;
  const Rgba grid = darker(colours::kGrid, 0.93);  // seen at a slant, grid lines thin out
  for (double x = f.x0; x <= f.x1 + 1e-9; x += f.step) ribbon(mk, {{x, f.y0}, {x, f.y1}}, 0.6 * lw, grid);
  for (double y = f.y0; y <= f.y1 + 1e-9; y += f.step) ribbon(mk, {{f.x0, y}, {f.x1, y}}, 0.6 * lw, grid);
  ribbon(mk, {{f.x0, f.y0}, {f.x1, f.y0}, {f.x1, f.y1}, {f.x0, f.y1}}, 0.9 * lw, over_floor(colours::kInk, 0.55), true);
  // Axes through the origin, where the floor has it.
  if (f.x0 < 0 && f.x1 > 0 && f.y0 < 0 && f.y1 > 0) {
    ribbon(mk, {{f.x0, 0}, {f.x1, 0}}, 1.1 * lw, over_floor(colours::kInk, 0.7));
    ribbon(mk, {{0, f.y0}, {0, f.y1}}, 1.1 * lw, over_floor(colours::kInk, 0.7));
  }

  // Sensor range around the true robot.
  if (scene.show_sensor && scene.has_truth && scene.sensor_range_m > 0) {
    const std::vector<Eigen::Vector2d> outline =
        ellipse_outline(scene.true_pose.head<2>(), scene.sensor_range_m, scene.sensor_range_m, 0, 96);
    fan(mk, scene.true_pose.head<2>(), outline, with_alpha(colours::kSensor, 0.10));
    ribbon(mk, outline, 0.9 * lw, over_floor(colours::kSensor, 0.75), true);
  }
  // Planned path, dashed, with its waypoints.
  if (!scene.waypoints_m.empty()) {
    dashed(mk, scene.waypoints_m, lw, 0.022 * s.span_m, 0.015 * s.span_m, colours::kPlanned);
    for (const Eigen::Vector2d& w : scene.waypoints_m) {
      const double r = 0.45 * s.robot_radius_m;
      fan(mk, w, ellipse_outline(w, r, r, 0, 24), colours::kBackground);
      ribbon(mk, ellipse_outline(w, r, r, 0, 24), 0.8 * lw, colours::kPlanned, true);
    }
  }
  // Observation rays.
  if (scene.show_rays) {
    for (std::size_t i = 0; i < scene.ray_origin_m.size() && i < scene.ray_end_m.size(); ++i) {
      ribbon(mk, {scene.ray_origin_m[i], scene.ray_end_m[i]}, 0.8 * lw, over_floor(colours::kRay, 0.9));
    }
  }
  // Landmark ellipses under the trajectories, the pose ellipse (the ellipsoid's shadow) on top.
  for (const SceneEstimate& e : scene.estimates) {
    for (const SceneLandmarkEstimate& l : e.landmarks) floor_ellipse(mk, l.ellipse, e.colour, 0.10, 0.8 * lw);
  }
  if (scene.has_truth) ribbon(mk, scene.true_trajectory_m, 1.3 * lw, over_floor(colours::kTruth, 0.85));
  for (const SceneEstimate& e : scene.estimates) ribbon(mk, e.trajectory_m, 1.3 * lw, over_floor(e.colour, 0.95));
  for (const SceneEstimate& e : scene.estimates) {
    if (e.has_pose_ellipse) floor_ellipse(mk, e.pose_ellipse, e.colour, 0.14, 0.9 * lw);
  }

  // Solids: pillars, robots, stems and true-pose markers.
  for (const Landmark& l : scene.true_landmarks) {
    cylinder(g.solids, {l.x_m, l.y_m}, s.pillar_radius_m, 0.0, s.pillar_height_m, colours::kLandmark, 28);
  }
  if (scene.has_truth) robot(g, scene.true_pose, s, colours::kTruth, Rgba::hex(0xf5f5f5));
  for (std::size_t i = 0; i < scene.estimates.size(); ++i) {
    const SceneEstimate& e = scene.estimates[i];
    if (e.trajectory_m.empty()) continue;
    const Rgba body = e.diverged ? colours::kDiverged : e.colour;
    robot(g, e.pose, s, body, Rgba::hex(0xf5f5f5));
    Eigen::Vector3d centre;
    Eigen::Matrix3d axes;
    if (!pose_ellipsoid(scene3d, settings, i, &centre, &axes)) continue;
    // The stem marks the estimated heading's level (zero of the heading axis).
    cylinder(g.solids, e.pose.head<2>(), 0.07 * s.robot_radius_m, s.robot_height_m, centre.z(), darker(body, 0.8), 8);
    const double r = 0.16 * s.robot_radius_m;
    const Eigen::Matrix3d dot = Eigen::Matrix3d::Identity() * r;
    ellipsoid(g.solids, centre, dot, darker(body, 0.8), 8);
    if (scene.has_truth) {
      // The true pose in the same (x, y, heading) space: inside the ellipsoid when the
      // filter's uncertainty covers its error.
      const double dh = std::remainder(scene.true_pose.z() - e.pose.z(), 2 * M_PI);
      const Eigen::Vector3d truth(scene.true_pose.x(), scene.true_pose.y(),
                                  centre.z() + dh * settings.heading_scale_m_per_rad);
      ellipsoid(g.solids, truth, Eigen::Matrix3d::Identity() * 1.6 * r, colours::kTruth, 10);
    }
  }
  // Translucent: estimated landmarks as discs, then the ellipsoids.
  for (const SceneEstimate& e : scene.estimates) {
    for (const SceneLandmarkEstimate& l : e.landmarks) {
      cylinder(g.translucent, l.mean_m, s.landmark_disc_radius_m, 0.0, s.landmark_disc_height_m,
               with_alpha(e.colour, 0.6), 28, true);
    }
  }
  for (std::size_t i = 0; i < scene.estimates.size(); ++i) {
    Eigen::Vector3d centre;
    Eigen::Matrix3d axes;
    if (scene.estimates[i].trajectory_m.empty() || !pose_ellipsoid(scene3d, settings, i, &centre, &axes)) continue;
    ellipsoid(g.translucent, centre, axes, with_alpha(scene.estimates[i].colour, 0.32), 28);
  }
}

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
// the 2-D colour, sides darken by at most 40%, so colours stay recognisable.
const char* kFragmentShader = R"GLSL(#version 330 core
in vec3 v_normal;
in vec4 v_colour;
uniform vec3 u_light;
out vec4 o_colour;
void main() {
  float shade = 1.0;
  float len = length(v_normal);
  if (len > 0.5) {
    vec3 n = v_normal / len;
    if (!gl_FrontFacing) n = -n;
    shade = 0.42 + 0.62 * max(dot(n, u_light), 0.0);
  }
  o_colour = vec4(min(v_colour.rgb * shade, vec3(1.0)), v_colour.a);
}
)GLSL";

// ---------------------------------------------------------------- labels with Cairo

void halo_text(cairo_t* cr, const std::string& text, double x, double y, double size_px, const Rgba& colour,
               bool bold = false) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size_px);
  cairo_new_path(cr);
  cairo_move_to(cr, x, y);
  cairo_text_path(cr, text.c_str());
  set_colour(cr, colours::kBackground, 0.85);
  cairo_set_line_width(cr, std::max(2.0, 0.22 * size_px));
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_stroke_preserve(cr);
  set_colour(cr, colour);
  cairo_fill(cr);
}

std::string sigma_label(double sigma) {
  char text[64];
  if (std::abs(sigma - std::round(sigma)) < 1e-9) std::snprintf(text, sizeof text, "%d\u03c3", static_cast<int>(std::lround(sigma)));
  else std::snprintf(text, sizeof text, "%g\u03c3", sigma);
  return text;
}

void draw_labels(cairo_t* cr, const Scene3d& scene3d, const View3dSettings& settings, const Camera3d& camera) {
  const Scene& scene = scene3d.scene;
  const View3dSizes s = view3d_sizes(scene);
  const FloorBox f = floor_box(scene, s);
  const double w = camera.width_px, h = camera.height_px;
  const double font = std::max(8.0, 14.0 * h / 720.0);
  auto visible = [&](const Eigen::Vector3d& p) { return p.z() > -1 && p.z() < 1 && p.x() > -50 && p.x() < w + 50; };

  // Tick labels along the near (south) and left (west) edges of the floor.
  const double label_step = f.step * std::max(1.0, std::ceil((f.x1 - f.x0) / f.step / 12.0));
  // The corner itself gets no label: an x and a y label would meet there.
  for (double x = std::floor(f.x0 / label_step + 1.0 + 1e-9) * label_step; x <= f.x1 + 1e-9; x += label_step) {
    const Eigen::Vector3d p = camera.project({x, f.y0 - 0.25 * f.step, 0});
    if (!visible(p)) continue;
    draw_text(cr, format_tick(std::abs(x) < 1e-9 ? 0.0 : x, label_step), p.x(), p.y(), 0.8 * font, Align::kCenter, VAlign::kTop);
  }
  for (double y = std::floor(f.y0 / label_step + 1.0 + 1e-9) * label_step; y <= f.y1 + 1e-9; y += label_step) {
    const Eigen::Vector3d p = camera.project({f.x0 - 0.3 * f.step, y, 0});
    if (!visible(p)) continue;
    draw_text(cr, format_tick(std::abs(y) < 1e-9 ? 0.0 : y, label_step), p.x(), p.y(), 0.8 * font, Align::kRight, VAlign::kMiddle);
  }
  {
    const Eigen::Vector3d px = camera.project({0.5 * (f.x0 + f.x1), f.y0 - 1.1 * f.step, 0});
    if (visible(px)) draw_text(cr, "x [m]", px.x(), px.y(), 0.9 * font, Align::kCenter, VAlign::kTop);
    const Eigen::Vector3d py = camera.project({f.x0 - 1.2 * f.step, 0.5 * (f.y0 + f.y1), 0});
    if (visible(py)) draw_text(cr, "y [m]", py.x(), py.y(), 0.9 * font, Align::kRight, VAlign::kMiddle);
  }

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
  std::vector<LegendEntry> entries;
  entries.push_back({"planned path, waypoints", colours::kPlanned, LegendEntry::Symbol::kDashed});
  if (scene.has_truth) entries.push_back({"true trajectory, robot", colours::kTruth, LegendEntry::Symbol::kLine});
  for (const SceneEstimate& e : scene.estimates) entries.push_back({e.filter + " estimate, robot", e.colour, LegendEntry::Symbol::kLine});
  entries.push_back({"true landmark (pillar)", colours::kLandmark, LegendEntry::Symbol::kSquare});
  bool any_map = false;
  for (const SceneEstimate& e : scene.estimates) any_map = any_map || !e.landmarks.empty();
  if (any_map) {
    entries.push_back({"estimated landmark (disc)", scene.estimates.size() == 1 ? scene.estimates[0].colour : colours::kInk,
                       LegendEntry::Symbol::kCircle});
  }
  if (scene.show_sensor && scene.has_truth && scene.sensor_range_m > 0) {
    entries.push_back({"sensor range", colours::kSensor, LegendEntry::Symbol::kCircle});
  }
  if (scene.show_rays) entries.push_back({"observation", colours::kRay, LegendEntry::Symbol::kRay});
  bool any_ellipsoid = false;
  for (bool b : scene3d.has_pose_cov) any_ellipsoid = any_ellipsoid || b;
  if (any_ellipsoid) {
    entries.push_back({"pose ellipsoid in (x, y, \u03b8)", scene.estimates.size() == 1 ? scene.estimates[0].colour : colours::kInk,
                       LegendEntry::Symbol::kBand});
    if (scene.has_truth) entries.push_back({"true pose in (x, y, \u03b8)", colours::kTruth, LegendEntry::Symbol::kPoint});
  }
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
    const double rad = f.step / k;
    std::snprintf(text, sizeof text, "(%g m = %.3g rad = %.3g\u00b0)", f.step, rad, rad * 180 / M_PI);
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

// One output size: the BGRA buffer, the Cairo surface over it and the multisampled FBO.
struct Target {
  int width_px = 0, height_px = 0;
  std::vector<unsigned char> pixels;
  SurfacePtr surface;  // after pixels: it points into them, so it goes first
  gl::MultisampleTarget multisample;
};

void upload_uniform(GLint location, const Eigen::Matrix4d& m) {
  const Eigen::Matrix4f f = m.cast<float>();
  glUniformMatrix4fv(location, 1, GL_FALSE, f.data());  // Eigen is column-major, as GL
}

}  // namespace

// ---------------------------------------------------------------- the renderer

struct View3dRenderer::Impl {
  // Declaration order is destruction order reversed: the context outlives every GL name,
  // and the bootstrap buffer outlives the context that may still point at it.
  std::vector<unsigned char> bootstrap = std::vector<unsigned char>(64 * 64 * 4);
  std::unique_ptr<gl::Context> context;
  gl::Program program;
  gl::VertexArray vertex_array;
  gl::Buffer vertex_buffer;
  GLint view_projection_location = -1, light_location = -1;
  std::vector<std::unique_ptr<Target>> targets;
  Target* current = nullptr;
  Geometry geometry;
  std::vector<Vertex> upload;
  std::size_t buffer_capacity = 0;  // vertices the GL buffer holds

  ~Impl() {
    std::string ignored;
    if (context) context->make_current(bootstrap.data(), 64, 64, &ignored);
    targets.clear();
    vertex_buffer.reset();
    vertex_array.reset();
    program.reset();
  }
};

View3dRenderer::View3dRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
View3dRenderer::~View3dRenderer() = default;

std::unique_ptr<View3dRenderer> View3dRenderer::create(std::string* error) {
  auto impl = std::make_unique<Impl>();
  impl->context = gl::Context::create(error);
  if (!impl->context) return nullptr;
  if (!impl->context->make_current(impl->bootstrap.data(), 64, 64, error)) return nullptr;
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
  const std::string errors = gl::take_errors();
  if (!errors.empty()) {
    *error = "OpenGL set-up of the 3-D view failed: " + errors;
    return nullptr;
  }
  return std::unique_ptr<View3dRenderer>(new View3dRenderer(std::move(impl)));
}

std::string View3dRenderer::description() const { return impl_->context->description(); }

cairo_surface_t* View3dRenderer::image() const { return impl_->current ? impl_->current->surface.get() : nullptr; }

bool View3dRenderer::render(const Scene3d& scene, const View3dSettings& settings, int width_px, int height_px,
                            std::string* error) {
  Impl& s = *impl_;
  s.current = nullptr;
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192) {
    *error = "3-D view: image size " + std::to_string(width_px) + "x" + std::to_string(height_px) + " out of range";
    return false;
  }
  Target* target = nullptr;
  for (const auto& t : s.targets) {
    if (t->width_px == width_px && t->height_px == height_px && t->multisample.samples == settings.samples) target = t.get();
  }
  const bool fresh = target == nullptr;
  if (fresh) {
    auto t = std::make_unique<Target>();
    t->width_px = width_px;
    t->height_px = height_px;
    const int stride = cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, width_px);
    if (stride != 4 * width_px) {  // OSMesa rows are exactly 4 * width bytes
      *error = "3-D view: Cairo stride differs from the GL row length";
      return false;
    }
    t->pixels.assign(static_cast<std::size_t>(stride) * static_cast<std::size_t>(height_px), 0);
    t->surface.reset(cairo_image_surface_create_for_data(t->pixels.data(), CAIRO_FORMAT_RGB24, width_px, height_px, stride));
    if (!surface_ok(t->surface.get(), error)) return false;
    target = t.get();
    s.targets.push_back(std::move(t));
  }
  if (!s.context->is_current(target->pixels.data()) &&
      !s.context->make_current(target->pixels.data(), width_px, height_px, error)) {
    return false;
  }
  if (fresh && !gl::make_multisample_target(width_px, height_px, settings.samples, &target->multisample, error)) {
    s.targets.pop_back();
    s.context->make_current(s.bootstrap.data(), 64, 64, error);
    *error = "3-D view: " + *error;
    return false;
  }

  const Camera3d camera = view3d_camera(scene, settings, width_px, height_px);
  Geometry& g = s.geometry;
  build(scene, settings, g);
  s.upload.clear();
  s.upload.reserve(g.floor.vertices.size() + g.markings.vertices.size() + g.solids.vertices.size() +
                   g.translucent.vertices.size());
  GLint first[4], count[4];
  int pass = 0;
  for (const Mesh* m : {&g.floor, &g.markings, &g.solids, &g.translucent}) {
    first[pass] = static_cast<GLint>(s.upload.size());
    count[pass] = static_cast<GLint>(m->vertices.size());
    s.upload.insert(s.upload.end(), m->vertices.begin(), m->vertices.end());
    ++pass;
  }

  glBindFramebuffer(GL_FRAMEBUFFER, target->multisample.framebuffer.get());
  glViewport(0, 0, width_px, height_px);
  const Rgba sky = Rgba::hex(0xe8ecf1);  // beyond the floor: a quiet blue-grey
  glClearColor(static_cast<float>(sky.r), static_cast<float>(sky.g), static_cast<float>(sky.b), 1.0f);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(s.program.get());
  upload_uniform(s.view_projection_location, camera.projection * camera.view);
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
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);

  // 1. Floor: writes depth so that nothing shows through it from below.
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_ALWAYS);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDrawArrays(GL_TRIANGLES, first[0], count[0]);
  // 2. Markings on the floor in painter's order: no depth at all, so no z-fighting.
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  glDrawArrays(GL_TRIANGLES, first[1], count[1]);
  // 3. Opaque solids.
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glDrawArrays(GL_TRIANGLES, first[2], count[2]);
  // 4. Translucent solids: inside faces first, then the outside, without writing depth.
  glEnable(GL_BLEND);
  glDepthMask(GL_FALSE);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_FRONT);
  glDrawArrays(GL_TRIANGLES, first[3], count[3]);
  glCullFace(GL_BACK);
  glDrawArrays(GL_TRIANGLES, first[3], count[3]);
  glDisable(GL_CULL_FACE);
  glDepthMask(GL_TRUE);
  std::string errors = gl::take_errors();
  if (!errors.empty()) {
    *error = "3-D view: drawing failed: " + errors;
    return false;
  }
  if (!s.context->resolve(target->multisample.framebuffer.get(), error)) return false;

  // Labels with Cairo, straight onto the buffer GL wrote.
  cairo_surface_mark_dirty(target->surface.get());
  {
    ContextPtr cr = make_context(target->surface.get());
    cairo_set_line_cap(cr.get(), CAIRO_LINE_CAP_ROUND);
    draw_labels(cr.get(), scene, settings, camera);
  }
  cairo_surface_flush(target->surface.get());
  if (!surface_ok(target->surface.get(), error)) return false;
  s.current = target;
  return true;
}

}  // namespace slamlab::render
