#include "render/view3d/labels.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "render/cairo_util.hpp"
#include "render/legend.hpp"
#include "render/plot.hpp"
#include "render/style.hpp"

namespace slamlab::render::v3d {

namespace {

// Text with a light halo, so that it reads over pillars and sky alike: the glyphs drawn at
// eight offsets in the background colour, then on top. (Stroking the glyph outlines looks
// the same and cost 0.1 ms a label, too much for 64 landmark ids a frame.)
void halo_text(cairo_t* cr, const std::string& text, double x, double y, double size_px,
               const Rgba& colour, bool bold = false) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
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
  if (std::abs(sigma - std::round(sigma)) < 1e-9)
    std::snprintf(text, sizeof text, "%d\u03c3", static_cast<int>(std::lround(sigma)));
  else
    std::snprintf(text, sizeof text, "%g\u03c3", sigma);
  return text;
}

}  // namespace

void draw_labels(cairo_t* cr, const Scene& scene, const View3dSettings& settings,
                 const Camera3d& camera) {
  const View3dFloor floor = view3d_floor(scene);
  const double w = camera.width_px;
  const double font = view3d_font_px(camera.height_px);
  auto visible = [&](const Eigen::Vector3d& p) {
    return p.z() > -1 && p.z() < 1 && p.x() > -50 && p.x() < w + 50;
  };

  // Landmark ids beside the pillar tops (not over them: the top keeps the pillar's colour).
  for (const Landmark& l : scene.true_landmarks) {
    const Eigen::Vector3d p = camera.project(pillar_top_m(scene, l));
    if (!visible(p)) continue;
    halo_text(cr, std::to_string(l.id), p.x() + 0.45 * font, p.y() - 0.35 * font, 0.9 * font,
              Rgba::hex(0x1b5e20), true);
  }

  // Title and time.
  halo_text(cr, scene.title, 1.1 * font, 1.0 * font + 1.1 * font, 1.35 * font, colours::kInk, true);
  {
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    const double width = text_width(cr, scene.subtitle, 1.05 * font);
    halo_text(cr, scene.subtitle, w - 1.0 * font - width, 1.0 * font + 1.05 * font, 1.05 * font,
              Rgba::hex(0x444444));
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
    std::snprintf(text, sizeof text, "height = heading at %s m/rad",
                  format_tick(k, k / 10).c_str());
    lines.push_back({text, colours::kInk});
    // One grid cell of height in radians and degrees, to read the ellipsoid off.
    const double rad = floor.grid_step_m / k;
    std::snprintf(text, sizeof text, "(%g m = %.3g rad = %.3g\u00b0)", floor.grid_step_m, rad,
                  rad * 180 / M_PI);
    lines.push_back({text, Rgba::hex(0x555555)});
  }
  if (std::abs(scene.ellipse_magnification - 1.0) > 1e-12) {
    char text[96];
    std::snprintf(text, sizeof text, "ellipses magnified \u00d7%g", scene.ellipse_magnification);
    lines.push_back({text, colours::kDiverged});
  }
  for (const std::string& l : scene.info_lines) lines.push_back({l, colours::kInk});
  for (const SceneEstimate& e : scene.estimates) {
    if (!e.status_text.empty())
      lines.push_back({e.filter + " " + e.status_text.substr(0, 40), colours::kDiverged});
  }
  double widest = 0;
  for (const auto& [text, colour] : lines) widest = std::max(widest, text_width(cr, text, lf));
  double y = top + 1.2 * lf + 1.45 * lf * static_cast<double>(entries.size()) + 1.6 * font;
  const double x = right - widest;
  cairo_rectangle(cr, x - 0.6 * lf, y - 1.3 * lf, widest + 1.2 * lf,
                  1.5 * lf * static_cast<double>(lines.size()) + 0.6 * lf);
  set_colour(cr, colours::kBackground, 0.85);
  cairo_fill(cr);
  for (const auto& [text, colour] : lines) {
    set_colour(cr, colour);
    draw_text(cr, text, x, y, lf, Align::kLeft, VAlign::kBaseline,
              colour.r > 0.7 && colour.g < 0.3);
    y += 1.5 * lf;
  }
}

}  // namespace slamlab::render::v3d
