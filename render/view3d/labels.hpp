#pragma once

// The labels of the 3-D view, drawn by Cairo over the finished picture: landmark ids, title
// and time, the legend with the heading scale and the facts under it.

#include <cairo.h>

#include "render/scene.hpp"
#include "render/view3d.hpp"

namespace slamlab::render::v3d {

void draw_labels(cairo_t* cr, const Scene& scene, const View3dSettings& settings,
                 const Camera3d& camera);

}  // namespace slamlab::render::v3d
