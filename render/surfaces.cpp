#include "render/surfaces.hpp"

#include "io/atomic_file.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>

#include <filesystem>

#include "render/cairo_util.hpp"
#include "render/png_writer.hpp"

namespace slamlab::render {

namespace {

bool finish(cairo_surface_t* surface, const std::string& temporary, const std::string& path,
            std::string* error) {
  cairo_surface_finish(surface);
  std::string status;
  if (!surface_ok(surface, &status)) {
    if (error) *error = "cannot write " + path + ": " + status;
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    return false;
  }
  return move_into_place(temporary, path, error);
}

cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

bool save_png(const DrawFunction& draw, int width_px, int height_px, const std::string& path,
              std::string* error) {
  SurfacePtr surface = make_image_surface(width_px, height_px);
  {
    ContextPtr cr = make_context(surface.get());
    draw(cr.get(), width_px, height_px);
  }
  // A figure or plot is written once, a frame hundreds of times: compress it harder
  // (level 6 is as small as 9 here and a third of its time, bench_render).
  PngSettings settings;
  settings.level = 6;
  return write_png(surface.get(), path, error, settings);
}

bool save_svg(const DrawFunction& draw, double width_pt, double height_pt, const std::string& path,
              std::string* error) {
  const std::string temporary = temporary_path_for(path);
  SurfacePtr surface(cairo_svg_surface_create(temporary.c_str(), width_pt, height_pt));
  {
    ContextPtr cr = make_context(surface.get());
    draw(cr.get(), width_pt, height_pt);
  }
  return finish(surface.get(), temporary, path, error);
}

bool save_pdf(const DrawFunction& draw, double width_pt, double height_pt, const std::string& path,
              std::string* error) {
  const std::string temporary = temporary_path_for(path);
  SurfacePtr surface(cairo_pdf_surface_create(temporary.c_str(), width_pt, height_pt));
  cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_CREATE_DATE,
                                 "2000-01-01T00:00:00Z");
  cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_CREATOR, "slamlab");
  {
    ContextPtr cr = make_context(surface.get());
    draw(cr.get(), width_pt, height_pt);
  }
  return finish(surface.get(), temporary, path, error);
}

std::string svg_string(const DrawFunction& draw, double width_pt, double height_pt) {
  std::string text;
  {
    SurfacePtr surface(
        cairo_svg_surface_create_for_stream(append_to_string, &text, width_pt, height_pt));
    {
      ContextPtr cr = make_context(surface.get());
      draw(cr.get(), width_pt, height_pt);
    }
    cairo_surface_finish(surface.get());
  }
  return text;
}

}  // namespace slamlab::render
