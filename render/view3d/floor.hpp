#pragma once

// The floor of the 3-D view and everything flat on it, drawn by Cairo through the camera:
// flat polygons clipped at the near plane and projected, so the geometry is exact and the
// anti-aliasing is Cairo's coverage. The part that does not change over a run is drawn
// apart, so that the renderer can draw it once and copy it.

#include <cairo.h>

#include <Eigen/Core>
#include <vector>

#include "render/scene.hpp"
#include "render/view3d.hpp"

namespace slamlab::render::v3d {

// What does not change over a run with a fixed camera: sky, floor, grid, axes, planned
// path, tick labels.
void draw_floor_static(cairo_t* cr, const Scene& scene, const Camera3d& camera);
// What changes from frame to frame: the sensor, rays, ellipses and trajectories.
void draw_floor_dynamic(cairo_t* cr, const Scene& scene, const Camera3d& camera);

// The static part depends on the camera, the size and these (constant over a run).
struct StaticKey {
  int width_px = 0, height_px = 0;
  Eigen::Matrix4d view = Eigen::Matrix4d::Zero(), projection = Eigen::Matrix4d::Zero();
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0, span_m = 0, robot_radius_m = 0;
  std::vector<Eigen::Vector2d> waypoints_m;
  bool operator==(const StaticKey& o) const {
    return width_px == o.width_px && height_px == o.height_px && view == o.view &&
           projection == o.projection && x0 == o.x0 && x1 == o.x1 && y0 == o.y0 && y1 == o.y1 &&
           span_m == o.span_m && robot_radius_m == o.robot_radius_m && waypoints_m == o.waypoints_m;
  }
};
StaticKey static_key(const Scene& scene, const Camera3d& camera);

}  // namespace slamlab::render::v3d
