#pragma once

// Cairo 2-D drawing of a Scene: frames and final figures. Works on any Cairo surface
// (image, SVG, PDF); device units are pixels or points.

#include <cairo.h>

#include "render/cairo_util.hpp"
#include "render/scene.hpp"
#include "render/view.hpp"

namespace slamlab::render {

// Where the parts of a frame go on a canvas of the given size.
struct FrameLayout {
  PixelRect canvas;
  PixelRect map;    // the framed map with its grid
  PixelRect panel;  // legend and facts on the right
  double font_px = 14.0;
};
FrameLayout frame_layout(double width_px, double height_px);

// The view that fits the scene's workspace into the layout's map rectangle.
WorldToPixel frame_view(const Scene& scene, const FrameLayout& layout);

void draw_scene(cairo_t* cr, const Scene& scene, const FrameLayout& layout,
                const WorldToPixel& view);

// The scene on a new opaque image surface.
SurfacePtr render_scene_image(const Scene& scene, int width_px, int height_px);

}  // namespace slamlab::render
