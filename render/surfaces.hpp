#pragma once

// Writes one drawing to PNG, SVG or PDF: the same draw function on three Cairo surfaces.
// Each file goes to a temporary name first and is renamed when complete.

#include <cairo.h>

#include <functional>
#include <string>

namespace slamlab::render {

using DrawFunction = std::function<void(cairo_t* cr, double width, double height)>;

bool save_png(const DrawFunction& draw, int width_px, int height_px, const std::string& path,
              std::string* error);
bool save_svg(const DrawFunction& draw, double width_pt, double height_pt, const std::string& path,
              std::string* error);
// The creation date is fixed so that the same input gives the same bytes.
bool save_pdf(const DrawFunction& draw, double width_pt, double height_pt, const std::string& path,
              std::string* error);

// SVG text of a drawing in memory (for the report).
std::string svg_string(const DrawFunction& draw, double width_pt, double height_pt);

}  // namespace slamlab::render
