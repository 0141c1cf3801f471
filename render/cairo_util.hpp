#pragma once

// Cairo handles owned by unique_ptr, and small drawing helpers shared by the 2-D renderers.
// Only render/ includes Cairo.

#include <cairo.h>

#include <memory>
#include <string>

#include "render/style.hpp"

namespace slamlab::render {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* surface) const { cairo_surface_destroy(surface); }
};
struct ContextDeleter {
  void operator()(cairo_t* cr) const { cairo_destroy(cr); }
};
using SurfacePtr = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using ContextPtr = std::unique_ptr<cairo_t, ContextDeleter>;

// An opaque RGB24 image surface (frames need no alpha; BGRX bytes on little-endian).
SurfacePtr make_image_surface(int width_px, int height_px);
ContextPtr make_context(cairo_surface_t* surface);

// Fails with the Cairo status text when the surface is in an error state.
bool surface_ok(cairo_surface_t* surface, std::string* error);

void set_colour(cairo_t* cr, const Rgba& colour);
void set_colour(cairo_t* cr, const Rgba& colour, double alpha);

enum class Align { kLeft, kCenter, kRight };
enum class VAlign { kTop, kMiddle, kBaseline, kBottom };

// DejaVu Sans text at (x, y) in device units; leaves no current point behind.
void draw_text(cairo_t* cr, const std::string& text, double x_px, double y_px, double size_px,
               Align align = Align::kLeft, VAlign valign = VAlign::kBaseline, bool bold = false);
double text_width(cairo_t* cr, const std::string& text, double size_px, bool bold = false);

}  // namespace slamlab::render
