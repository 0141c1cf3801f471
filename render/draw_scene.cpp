#include "render/draw_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "render/legend.hpp"
#include "render/plot.hpp"
#include "render/polyline.hpp"
#include "render/style.hpp"

namespace slamlab::render {

FrameLayout frame_layout(double width_px, double height_px) {
  FrameLayout layout;
  layout.canvas = {0, 0, width_px, height_px};
  // Type scales with the canvas height; 14 px at 720 px.
  layout.font_px = std::max(8.0, 14.0 * height_px / 720.0);
  const double f = layout.font_px;
  const double panel_width = std::min(width_px * 0.25, 19.0 * f);
  const double left = 4.6 * f, top = 3.6 * f, bottom = 3.4 * f, gap = 1.4 * f;
  layout.map = {left, top, width_px - left - gap - panel_width - 0.8 * f, height_px - top - bottom};
  layout.panel = {layout.map.right() + gap, top, panel_width, layout.map.height_px};
  return layout;
}

WorldToPixel frame_view(const Scene& scene, const FrameLayout& layout) {
  return fit_world_to_pixel(scene.workspace, layout.map, 0.05);
}

namespace {

// Thinned to what the pixels show: a trajectory of a long run has far more points than
// pixels along it.
void polyline(cairo_t* cr, const WorldToPixel& view, const std::vector<Eigen::Vector2d>& points_m) {
  std::vector<PixelPoint> points;
  points.reserve(points_m.size());
  for (const Eigen::Vector2d& p : points_m) {
    if (!p.allFinite()) continue;
    const Eigen::Vector2d q = view(p);
    points.push_back({q.x(), q.y()});
  }
  append_polyline(cr, thin_for_drawing(points));
}

// A trajectory of the scene (track -1: the truth): through the thinner when there is one
// and the scene says which record's path it is a prefix of.
void trajectory(cairo_t* cr, const WorldToPixel& view, const Scene& scene, int track,
                const std::vector<Eigen::Vector2d>& points_m, PathThinner* thinner) {
  if (thinner == nullptr || scene.source == nullptr) {
    polyline(cr, view, points_m);
    return;
  }
  append_polyline(cr, thinner->thin(scene.source, track, view, points_m));
}

bool same_view(const WorldToPixel& a, const WorldToPixel& b) {
  return a.scale_px_per_m == b.scale_px_per_m && a.origin_x_px == b.origin_x_px &&
         a.origin_y_px == b.origin_y_px;
}

void ellipse_path(cairo_t* cr, const WorldToPixel& view, const Ellipse& e) {
  const Eigen::Vector2d c = view(e.center_m);
  const double a = std::max(e.semi_major_m * view.scale_px_per_m, 0.5);
  const double b = std::max(e.semi_minor_m * view.scale_px_per_m, 0.5);
  cairo_save(cr);
  cairo_translate(cr, c.x(), c.y());
  cairo_rotate(cr, -e.angle_rad);  // y is flipped on the page
  cairo_scale(cr, a, b);
  cairo_new_sub_path(cr);
  cairo_arc(cr, 0, 0, 1, 0, 2 * M_PI);
  cairo_restore(cr);
}

void robot(cairo_t* cr, const WorldToPixel& view, const Pose2& pose, double radius_px,
           const Rgba& colour, bool filled) {
  const Eigen::Vector2d c = view(pose.head<2>());
  cairo_new_path(cr);
  cairo_arc(cr, c.x(), c.y(), radius_px, 0, 2 * M_PI);
  if (filled) {
    set_colour(cr, colour, 0.9);
    cairo_fill_preserve(cr);
    set_colour(cr, colours::kBackground);
  } else {
    set_colour(cr, colours::kBackground, 0.85);
    cairo_fill_preserve(cr);
    set_colour(cr, colour);
  }
  cairo_set_line_width(cr, 2.0);
  cairo_stroke(cr);
  // Heading line from the centre beyond the rim.
  cairo_move_to(cr, c.x(), c.y());
  cairo_line_to(cr, c.x() + 1.7 * radius_px * std::cos(pose.z()),
                c.y() - 1.7 * radius_px * std::sin(pose.z()));
  set_colour(cr, colour);
  cairo_set_line_width(cr, 2.4);
  cairo_stroke(cr);
}

void grid_and_axes(cairo_t* cr, const FrameLayout& layout, const WorldToPixel& view) {
  const PixelRect& m = layout.map;
  const double f = layout.font_px;
  const WorldBounds shown = view.visible(m);
  // One step for both axes: equal scale, square grid cells.
  // About one grid line per 90 px of the longer side.
  const double lines = std::max(3.0, std::max(m.width_px, m.height_px) / (6.4 * f));
  const double step = nice_number(std::max(shown.width_m(), shown.height_m()) / lines, true);
  auto ticks_with = [&](double lo, double hi) {
    std::vector<double> t;
    for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) {
      t.push_back(std::abs(v) < 1e-9 * step ? 0.0 : v);
    }
    return t;
  };
  const std::vector<double> x_ticks = ticks_with(shown.min_x_m, shown.max_x_m);
  const std::vector<double> y_ticks = ticks_with(shown.min_y_m, shown.max_y_m);
  cairo_set_line_width(cr, 1.0);
  set_colour(cr, colours::kGrid);
  for (double x : x_ticks) {
    const double px = std::round(view({x, 0}).x()) + 0.5;
    cairo_move_to(cr, px, m.y_px);
    cairo_line_to(cr, px, m.bottom());
  }
  for (double y : y_ticks) {
    const double py = std::round(view({0, y}).y()) + 0.5;
    cairo_move_to(cr, m.x_px, py);
    cairo_line_to(cr, m.right(), py);
  }
  cairo_stroke(cr);
  set_colour(cr, colours::kInk);
  cairo_rectangle(cr, std::round(m.x_px) + 0.5, std::round(m.y_px) + 0.5, std::round(m.width_px),
                  std::round(m.height_px));
  cairo_stroke(cr);
  const double tick = 0.35 * f;
  for (double x : x_ticks) {
    const double px = std::round(view({x, 0}).x()) + 0.5;
    cairo_move_to(cr, px, m.bottom());
    cairo_line_to(cr, px, m.bottom() + tick);
    cairo_stroke(cr);
    draw_text(cr, format_tick(x, step), px, m.bottom() + tick + 2, 0.86 * f, Align::kCenter,
              VAlign::kTop);
  }
  for (double y : y_ticks) {
    const double py = std::round(view({0, y}).y()) + 0.5;
    cairo_move_to(cr, m.x_px - tick, py);
    cairo_line_to(cr, m.x_px, py);
    cairo_stroke(cr);
    draw_text(cr, format_tick(y, step), m.x_px - tick - 3, py, 0.86 * f, Align::kRight,
              VAlign::kMiddle);
  }
  draw_text(cr, "x [m]", m.x_px + m.width_px / 2, layout.canvas.bottom() - 0.45 * f, f,
            Align::kCenter, VAlign::kBottom);
  cairo_save(cr);
  cairo_translate(cr, 0.5 * f, m.y_px + m.height_px / 2);
  cairo_rotate(cr, -M_PI / 2);
  draw_text(cr, "y [m]", 0, 0, f, Align::kCenter, VAlign::kTop);
  cairo_restore(cr);
}

void scale_bar(cairo_t* cr, const FrameLayout& layout, const WorldToPixel& view) {
  const PixelRect& m = layout.map;
  const double f = layout.font_px;
  const double length_m = nice_number(0.18 * m.width_px / view.scale_px_per_m, true);
  const double length_px = length_m * view.scale_px_per_m;
  const double x0 = m.x_px + f, y0 = m.bottom() - f;
  cairo_rectangle(cr, x0 - 0.5 * f, y0 - 1.9 * f, length_px + f, 2.5 * f);
  set_colour(cr, colours::kBackground, 0.8);
  cairo_fill(cr);
  set_colour(cr, colours::kInk);
  cairo_set_line_width(cr, 2.0);
  cairo_move_to(cr, x0, y0 - 0.35 * f);
  cairo_line_to(cr, x0, y0);
  cairo_line_to(cr, x0 + length_px, y0);
  cairo_line_to(cr, x0 + length_px, y0 - 0.35 * f);
  cairo_stroke(cr);
  char label[32];
  std::snprintf(label, sizeof label, "%s m", format_tick(length_m, length_m).c_str());
  draw_text(cr, label, x0 + length_px / 2, y0 - 0.5 * f, 0.86 * f, Align::kCenter, VAlign::kBottom);
}

std::string sigma_text(const Scene& scene) {
  char text[96];
  std::snprintf(text, sizeof text, "ellipses: %s\u03c3",
                format_tick(scene.ellipse_sigma, 0.1).c_str());
  std::string s = text;
  if (std::abs(scene.ellipse_sigma - std::round(scene.ellipse_sigma)) < 1e-9) {
    std::snprintf(text, sizeof text, "ellipses: %d\u03c3",
                  static_cast<int>(std::lround(scene.ellipse_sigma)));
    s = text;
  }
  return s;
}

void side_panel(cairo_t* cr, const Scene& scene, const FrameLayout& layout) {
  const double f = layout.font_px;
  const PixelRect& p = layout.panel;
  const std::vector<LegendEntry> entries = scene_legend(scene, ViewKind::k2d);
  // The legend's own width decides where it starts; right-align it to the panel.
  double widest = 0;
  for (const LegendEntry& e : entries) widest = std::max(widest, text_width(cr, e.label, 0.9 * f));
  const double legend_width = 0.6 * 0.9 * f * 2.7 + 2.0 * 0.9 * f + widest;
  draw_legend(cr, entries, std::min(p.right(), p.x_px + legend_width), p.y_px, 0.9 * f);

  double y = p.y_px + 1.45 * 0.9 * f * static_cast<double>(entries.size()) + 2.4 * f;
  set_colour(cr, colours::kInk);
  draw_text(cr, sigma_text(scene), p.x_px, y, 0.9 * f);
  y += 1.5 * f;
  if (std::abs(scene.ellipse_magnification - 1.0) > 1e-12) {
    // A magnified ellipse must say so, or the picture overstates the uncertainty.
    char text[96];
    std::snprintf(text, sizeof text, "ellipses magnified \u00d7%g", scene.ellipse_magnification);
    set_colour(cr, colours::kDiverged);
    draw_text(cr, text, p.x_px, y, 0.9 * f, Align::kLeft, VAlign::kBaseline, true);
    y += 1.5 * f;
  }
  set_colour(cr, colours::kInk);
  for (const std::string& line : scene.info_lines) {
    draw_text(cr, line, p.x_px, y, 0.9 * f);
    y += 1.5 * f;
  }
  for (const SceneEstimate& e : scene.estimates) {
    if (e.status_text.empty()) continue;
    set_colour(cr, colours::kDiverged);
    draw_text(cr, e.filter + " " + e.status_text.substr(0, 40), p.x_px, y, 0.9 * f, Align::kLeft,
              VAlign::kBaseline, true);
    y += 1.5 * f;
  }
}

}  // namespace

std::vector<PixelPoint> PathThinner::thin(const RunRecord* source, int track,
                                          const WorldToPixel& view,
                                          const std::vector<Eigen::Vector2d>& points_m) {
  Path* path = nullptr;
  for (Path& p : paths_)
    if (p.source == source && p.track == track && same_view(p.view, view)) path = &p;
  const std::size_t n = points_m.size();
  if (path != nullptr && n > 0) {
    // Not a prefix of what was added (another record at the same address): start again.
    const std::size_t common = std::min(n, path->points_m.size());
    if (common > 0 &&
        (path->points_m[0] != points_m[0] || path->points_m[common - 1] != points_m[common - 1])) {
      *path = Path{};
      path->source = source;
      path->track = track;
      path->view = view;
    }
  }
  if (path == nullptr) {
    paths_.emplace_back();
    path = &paths_.back();
    path->source = source;
    path->track = track;
    path->view = view;
  }
  for (std::size_t i = path->points_m.size(); i < n; ++i) {
    const Eigen::Vector2d& p = points_m[i];
    path->points_m.push_back(p);
    const std::size_t before = path->finite_after.empty() ? 0 : path->finite_after.back();
    if (p.allFinite()) {
      const Eigen::Vector2d q = view(p);
      path->simplifier.add({q.x(), q.y()});
      ++points_simplified_;
    }
    path->finite_after.push_back(before + (p.allFinite() ? 1 : 0));
  }
  if (n == 0) return {};
  return snap_for_drawing(path->simplifier.prefix(path->finite_after[n - 1]));
}

void draw_scene(cairo_t* cr, const Scene& scene, const FrameLayout& layout,
                const WorldToPixel& view, PathThinner* thinner) {
  const double f = layout.font_px;
  const double unit = f / 14.0;  // line widths and marker sizes follow the type size
  cairo_save(cr);
  set_colour(cr, colours::kBackground);
  cairo_paint(cr);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);

  grid_and_axes(cr, layout, view);

  const PixelRect& m = layout.map;
  cairo_save(cr);
  cairo_rectangle(cr, m.x_px + 1, m.y_px + 1, m.width_px - 1, m.height_px - 1);
  cairo_clip(cr);

  // Sensor range around the true robot.
  if (scene.show_sensor && scene.has_truth && scene.sensor_range_m > 0) {
    const Eigen::Vector2d c = view(scene.true_pose.head<2>());
    cairo_new_path(cr);
    cairo_arc(cr, c.x(), c.y(), scene.sensor_range_m * view.scale_px_per_m, 0, 2 * M_PI);
    set_colour(cr, colours::kSensor, 0.07);
    cairo_fill_preserve(cr);
    set_colour(cr, colours::kSensor, 0.7);
    cairo_set_line_width(cr, 1.2 * unit);
    cairo_stroke(cr);
  }

  // Planned path, dashed, with its waypoints.
  if (!scene.waypoints_m.empty()) {
    polyline(cr, view, scene.waypoints_m);
    const double dashes[] = {7.0 * unit, 5.0 * unit};
    cairo_set_dash(cr, dashes, 2, 0);
    set_colour(cr, colours::kPlanned);
    cairo_set_line_width(cr, 1.4 * unit);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    // A marker within a radius of one drawn is mostly hidden by it: left out, so dense
    // waypoints cost the markers their pixels can show.
    const double marker_radius_px = 3.5 * unit;
    std::vector<PixelPoint> centres;
    centres.reserve(scene.waypoints_m.size());
    for (const Eigen::Vector2d& w : scene.waypoints_m) {
      const Eigen::Vector2d q = view(w);
      centres.push_back({q.x(), q.y()});
    }
    for (const std::size_t i : separated_markers(centres, marker_radius_px)) {
      const PixelPoint& q = centres[i];
      cairo_new_path(cr);
      cairo_arc(cr, q.x_px, q.y_px, marker_radius_px, 0, 2 * M_PI);
      set_colour(cr, colours::kBackground);
      cairo_fill_preserve(cr);
      set_colour(cr, colours::kPlanned);
      cairo_set_line_width(cr, 1.4 * unit);
      cairo_stroke(cr);
    }
  }

  // Rays to the landmarks observed at this step.
  if (scene.show_rays) {
    for (std::size_t i = 0; i < scene.ray_origin_m.size() && i < scene.ray_end_m.size(); ++i) {
      const Eigen::Vector2d a = view(scene.ray_origin_m[i]), b = view(scene.ray_end_m[i]);
      cairo_move_to(cr, a.x(), a.y());
      cairo_line_to(cr, b.x(), b.y());
    }
    set_colour(cr, colours::kRay, 0.9);
    cairo_set_line_width(cr, 1.2 * unit);
    cairo_stroke(cr);
  }

  // Reference fixes (GPS) under the trajectories: small hollow dots.
  if (!scene.reference_points_m.empty()) {
    set_colour(cr, colours::kTruth, 0.75);
    cairo_set_line_width(cr, 0.9 * unit);
    for (const Eigen::Vector2d& p : scene.reference_points_m) {
      const Eigen::Vector2d c = view(p);
      cairo_new_sub_path(cr);
      cairo_arc(cr, c.x(), c.y(), 2.2 * unit, 0, 2 * M_PI);
    }
    cairo_stroke(cr);
  }

  // Trajectories: truth under the estimates.
  if (scene.has_truth && scene.true_trajectory_m.size() > 1) {
    trajectory(cr, view, scene, -1, scene.true_trajectory_m, thinner);
    set_colour(cr, colours::kTruth, 0.85);
    cairo_set_line_width(cr, 1.8 * unit);
    cairo_stroke(cr);
  }
  // Several estimators: each path its own dash pattern as well as colour, so the figure
  // reads in black and white (the legend shows the same patterns).
  for (std::size_t i = 0; i < scene.estimates.size(); ++i) {
    const SceneEstimate& e = scene.estimates[i];
    if (e.trajectory_m.size() < 2) continue;
    trajectory(cr, view, scene, e.track_index, e.trajectory_m,
               e.track_index >= 0 ? thinner : nullptr);
    set_colour(cr, e.colour, 0.95);
    cairo_set_line_width(cr, 1.8 * unit);
    std::vector<double> dash;
    if (scene.estimates.size() > 1) dash = series_dash(static_cast<int>(i));
    for (double& d : dash) d *= 1.6 * unit;
    cairo_set_dash(cr, dash.data(), static_cast<int>(dash.size()), 0);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }

  // Particles, under the landmarks and ellipses: a dot with a short heading tick each, its
  // opacity growing with its weight (a particle of the uniform weight 1/n, or heavier, is
  // drawn at full strength), so a weighted cloud shows where the posterior is.
  for (const SceneEstimate& e : scene.estimates) {
    if (e.particles.empty()) continue;
    const double dot_px = 1.4 * unit, tick_px = 5.0 * unit;
    const double n = static_cast<double>(e.particles.size());
    cairo_set_line_width(cr, 0.9 * unit);
    for (const PoseSample& p : e.particles) {
      if (!p.pose.allFinite()) continue;
      const double strength = std::sqrt(std::clamp(p.weight * n, 0.0, 1.0));
      const Eigen::Vector2d q = view(p.pose.head<2>());
      cairo_new_path(cr);
      cairo_move_to(cr, q.x(), q.y());
      cairo_line_to(cr, q.x() + tick_px * std::cos(p.pose.z()),
                    q.y() - tick_px * std::sin(p.pose.z()));
      set_colour(cr, e.colour, 0.08 + 0.5 * strength);
      cairo_stroke(cr);
      cairo_arc(cr, q.x(), q.y(), dot_px, 0, 2 * M_PI);
      set_colour(cr, e.colour, 0.1 + 0.65 * strength);
      cairo_fill(cr);
    }
  }

  // True landmarks with their ids.
  const double half = 5.0 * unit;
  for (const Landmark& l : scene.true_landmarks) {
    const Eigen::Vector2d q = view({l.x_m, l.y_m});
    cairo_rectangle(cr, q.x() - half, q.y() - half, 2 * half, 2 * half);
    set_colour(cr, colours::kLandmark);
    cairo_fill(cr);
    set_colour(cr, Rgba::hex(0x1b5e20));
    draw_text(cr, std::to_string(l.id), q.x() + half + 2 * unit, q.y() - half - 1 * unit, 0.8 * f,
              Align::kLeft, VAlign::kBottom);
  }

  // Estimated landmarks and their ellipses; the pose ellipse.
  for (const SceneEstimate& e : scene.estimates) {
    for (const SceneLandmarkEstimate& l : e.landmarks) {
      ellipse_path(cr, view, l.ellipse);
      set_colour(cr, e.colour, 0.10);
      cairo_fill_preserve(cr);
      set_colour(cr, e.colour, 0.9);
      cairo_set_line_width(cr, 1.3 * unit);
      cairo_stroke(cr);
      const Eigen::Vector2d q = view(l.mean_m);
      const double s = 3.5 * unit;
      cairo_move_to(cr, q.x() - s, q.y() - s);
      cairo_line_to(cr, q.x() + s, q.y() + s);
      cairo_move_to(cr, q.x() - s, q.y() + s);
      cairo_line_to(cr, q.x() + s, q.y() - s);
      cairo_set_line_width(cr, 1.6 * unit);
      cairo_stroke(cr);
    }
    // Tentative landmarks: a small ring each, no ellipse (not yet part of the map).
    for (const Eigen::Vector2d& t : e.provisional_m) {
      const Eigen::Vector2d q = view(t);
      cairo_new_sub_path(cr);
      cairo_arc(cr, q.x(), q.y(), 2.2 * unit, 0, 2 * M_PI);
    }
    if (!e.provisional_m.empty()) {
      set_colour(cr, e.colour, 0.9);
      cairo_set_line_width(cr, 1.0 * unit);
      cairo_stroke(cr);
    }
    if (e.has_pose_ellipse) {
      ellipse_path(cr, view, e.pose_ellipse);
      set_colour(cr, e.colour, 0.14);
      cairo_fill_preserve(cr);
      set_colour(cr, e.colour);
      cairo_set_line_width(cr, 1.5 * unit);
      cairo_stroke(cr);
    }
  }

  // Robots on top: the truth hollow, the estimate filled.
  if (scene.has_truth) robot(cr, view, scene.true_pose, 8.0 * unit, colours::kTruth, false);
  for (const SceneEstimate& e : scene.estimates) {
    if (e.trajectory_m.empty()) continue;
    robot(cr, view, e.pose, 6.5 * unit, e.diverged ? colours::kDiverged : e.colour, true);
  }
  scale_bar(cr, layout, view);
  cairo_restore(cr);  // clip

  // Title line.
  set_colour(cr, colours::kInk);
  draw_text(cr, scene.title, m.x_px, 1.0 * f, 1.35 * f, Align::kLeft, VAlign::kTop, true);
  set_colour(cr, Rgba::hex(0x444444));
  draw_text(cr, scene.subtitle, layout.canvas.right() - 1.0 * f, 1.0 * f + 0.3 * f, 1.05 * f,
            Align::kRight, VAlign::kTop);

  side_panel(cr, scene, layout);
  cairo_restore(cr);
}

SurfacePtr render_scene_image(const Scene& scene, int width_px, int height_px,
                              PathThinner* thinner) {
  SurfacePtr surface = make_image_surface(width_px, height_px);
  ContextPtr cr = make_context(surface.get());
  const FrameLayout layout = frame_layout(width_px, height_px);
  draw_scene(cr.get(), scene, layout, frame_view(scene, layout), thinner);
  cairo_surface_flush(surface.get());
  return surface;
}

}  // namespace slamlab::render
