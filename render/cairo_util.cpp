#include "render/cairo_util.hpp"

namespace slamlab::render {

SurfacePtr make_image_surface(int width_px, int height_px) {
  return SurfacePtr(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width_px, height_px));
}

ContextPtr make_context(cairo_surface_t* surface) { return ContextPtr(cairo_create(surface)); }

bool surface_ok(cairo_surface_t* surface, std::string* error) {
  const cairo_status_t status = cairo_surface_status(surface);
  if (status == CAIRO_STATUS_SUCCESS) return true;
  if (error) *error = cairo_status_to_string(status);
  return false;
}

void set_colour(cairo_t* cr, const Rgba& colour) {
  cairo_set_source_rgba(cr, colour.r, colour.g, colour.b, colour.a);
}

void set_colour(cairo_t* cr, const Rgba& colour, double alpha) {
  cairo_set_source_rgba(cr, colour.r, colour.g, colour.b, alpha);
}

namespace {
void select_font(cairo_t* cr, double size_px, bool bold) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size_px);
}
}  // namespace

double text_width(cairo_t* cr, const std::string& text, double size_px, bool bold) {
  select_font(cr, size_px, bold);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  return extents.x_advance;
}

void draw_text(cairo_t* cr, const std::string& text, double x_px, double y_px, double size_px,
               Align align, VAlign valign, bool bold) {
  select_font(cr, size_px, bold);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  double x = x_px;
  if (align == Align::kCenter) x -= extents.x_advance / 2.0;
  if (align == Align::kRight) x -= extents.x_advance;
  // Vertical placement from font metrics, not from the ink, so labels of one row line up.
  cairo_font_extents_t font;
  cairo_font_extents(cr, &font);
  double y = y_px;
  if (valign == VAlign::kTop) y += font.ascent;
  if (valign == VAlign::kMiddle) y += (font.ascent - font.descent) / 2.0;
  if (valign == VAlign::kBottom) y -= font.descent;
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, text.c_str());
  // cairo_show_text leaves a current point; a following arc would connect to it.
  cairo_new_path(cr);
}

}  // namespace slamlab::render
