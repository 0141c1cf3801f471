#pragma once

// Cairo 2-D drawing of a Scene: frames and final figures. Works on any Cairo surface
// (image, SVG, PDF); device units are pixels or points.

#include <cairo.h>

#include <cstddef>
#include <vector>

#include "render/cairo_util.hpp"
#include "render/polyline.hpp"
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

// The trajectories of a run's frames, each simplified once for the whole run: a frame draws
// the prefix up to its step, identical to simplifying that prefix, so a frame's cost does
// not grow with the steps before it. Used by one thread (a painter owns one); paths are
// told apart by the scene's source record, the track and the view.
class PathThinner {
 public:
  // The drawn polyline of points_m (a prefix of the path `track` of `source`; -1: the truth).
  std::vector<PixelPoint> thin(const RunRecord* source, int track, const WorldToPixel& view,
                               const std::vector<Eigen::Vector2d>& points_m);
  // Points passed through the simplifier so far, over all paths: a run's length per path
  // and view, however many frames are drawn.
  std::size_t points_simplified() const { return points_simplified_; }

 private:
  struct Path {
    const RunRecord* source = nullptr;
    int track = 0;
    WorldToPixel view;
    std::vector<Eigen::Vector2d> points_m;  // as added, for checking the prefix
    std::vector<std::size_t> finite_after;  // finite points among the first i + 1
    PolylineSimplifier simplifier{kPolylineTolerancePx};
  };
  std::vector<Path> paths_;
  std::size_t points_simplified_ = 0;
};

// With a thinner, the scene's trajectories from a record are drawn through it.
void draw_scene(cairo_t* cr, const Scene& scene, const FrameLayout& layout,
                const WorldToPixel& view, PathThinner* thinner = nullptr);

// The scene on a new opaque image surface.
SurfacePtr render_scene_image(const Scene& scene, int width_px, int height_px,
                              PathThinner* thinner = nullptr);

}  // namespace slamlab::render
