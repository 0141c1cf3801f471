#pragma once

// The 3-D view of a run: a perspective picture of the floor with the robot, the landmarks
// as pillars and the pose covariance as an ellipsoid in (x, y, heading), rendered off-screen
// with OpenGL (OSMesa or EGL, see view3d/gl_context.hpp) and labelled with Cairo on the same
// buffer. It reads the same Scene as the 2-D renderer (scene.hpp), including the full 3x3
// pose covariance that only this view draws.

#include <cairo.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "record/run_record.hpp"
#include "render/scene.hpp"

namespace slamlab::render {

enum class CameraMode { kFixed, kFollow };
// "fixed" or "follow"; false for anything else.
bool parse_camera_mode(const std::string& text, CameraMode* mode);

// Settings that stay constant over a run, so that the frames of an animation agree.
struct View3dSettings {
  CameraMode camera = CameraMode::kFixed;
  int samples = 4;  // multisampling; 4 works on llvmpipe, 8 does not
  // Heading drawn on the vertical axis of the ellipsoid: metres per radian (legend says it).
  double heading_scale_m_per_rad = 10.0;
  // Height of the ellipsoid's centre above the floor (the estimated heading's level).
  double ellipsoid_center_height_m = 0.5;
  // The fixed camera keeps this height in view over robot_area_m, where the robot drives:
  // the top of most of the run's ellipsoids. 0 or an empty area: not framed.
  double ellipsoid_top_m = 0.0;
  WorldBounds robot_area_m;
};

// Chooses the heading scale (a 1-2-5 number making the typical 3-sigma heading extent about
// as tall as the position extent is wide, unless heading_scale_m_per_rad > 0 fixes it) and
// the ellipsoid height from the whole run.
View3dSettings view3d_settings(const RunRecord& record, const SceneOptions& options,
                               CameraMode camera, double heading_scale_m_per_rad = 0.0);

// Sizes of the solids, in metres, from the span of the scene's workspace.
struct View3dSizes {
  double span_m = 1.0;
  double pillar_radius_m = 0.1, pillar_height_m = 1.0;
  double robot_radius_m = 0.2, robot_height_m = 0.2;
  double landmark_disc_radius_m = 0.15, landmark_disc_height_m = 0.05;
  double line_width_m = 0.05;
};
View3dSizes view3d_sizes(const Scene& scene);

// The floor: the workspace rounded out to whole grid cells, the cell a 1-2-5 number of
// metres giving about 14 cells along the longer side (0.2 m for a 2 m lab, 2 m for a 40 m hall).
struct View3dFloor {
  double min_x_m = 0, max_x_m = 1, min_y_m = 0, max_y_m = 1;
  double grid_step_m = 1.0;
};
View3dFloor view3d_floor(const Scene& scene);

// The tick values labelled along the floor's near (south) edge (x) and left (west) edge
// (y); the near-left corner is left out, where the two rows of labels meet.
struct View3dTicks {
  double step_m = 1.0;
  std::vector<double> x_m, y_m;
};
View3dTicks view3d_ticks(const View3dFloor& floor);

// The label font size of a picture of this height (14 px at 720 px).
double view3d_font_px(int height_px);

// The centre of the top face of a landmark's pillar.
Eigen::Vector3d pillar_top_m(const Scene& scene, const Landmark& landmark);

// A pinhole camera: world metres (z up) to pixels (x right, y down, origin at the top-left
// corner of the top-left pixel).
struct Camera3d {
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();
  Eigen::Vector3d eye_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();
  int width_px = 1, height_px = 1;
  // (x_px, y_px, depth in [-1, 1]); depth outside that range is not visible.
  Eigen::Vector3d project(const Eigen::Vector3d& world_m) const;
};

// The camera a frame of this scene is drawn with: fixed (oblique from the south-south-west,
// the whole floor with its tick labels, the pillars and the ellipsoids' height framed as
// large as the picture allows, beside or under the legend in the top right corner; it
// depends only on what is constant over a run, so frames do not jump) or following the
// robot (the same direction, framing the robot's surroundings left of the legend).
Camera3d view3d_camera(const Scene& scene, const View3dSettings& settings, int width_px,
                       int height_px);

// The ellipsoid of estimate `index` as centre + axes * u over unit vectors u: the columns
// of axes are its semi-axes (right-handed), heading mapped to height at the settings'
// scale, sigma and magnification from the scene. False when the estimate has none.
bool pose_ellipsoid(const Scene& scene, const View3dSettings& settings, std::size_t index,
                    Eigen::Vector3d* centre_m, Eigen::Matrix3d* axes_m);

// Points on the surface of the ellipsoid of estimate `index` in world metres (heading
// mapped to height as the renderer does), empty when there is none; for tests.
std::vector<Eigen::Vector3d> pose_ellipsoid_points(const Scene& scene,
                                                   const View3dSettings& settings,
                                                   std::size_t index, int rings = 48);

// Where the last render's time went (wall clock, seconds), for the benchmark.
struct View3dTimings {
  double geometry_s = 0;   // solids built on the CPU, their screen coverage
  double floor_s = 0;      // the floor with Cairo (the unchanging part copied when it can be)
  double solids_s = 0;     // OpenGL: clear, draw, resolve, read back
  double composite_s = 0;  // the solids over the floor
  double labels_s = 0;     // Cairo text and legend
};

// Owns an off-screen GL context and its buffers and shaders; one per thread.
class View3dRenderer {
 public:
  // Null with the reason in *error (no context, shaders that do not build, ...).
  static std::unique_ptr<View3dRenderer> create(std::string* error);
  ~View3dRenderer();
  View3dRenderer(const View3dRenderer&) = delete;
  View3dRenderer& operator=(const View3dRenderer&) = delete;

  // Draws the scene; on success image() holds it until the next call. False with the
  // reason on a GL failure (e.g. multisampling not available at that size).
  bool render(const Scene& scene, const View3dSettings& settings, int width_px, int height_px,
              std::string* error);
  // An RGB24 Cairo surface over the rendered buffer (owned by the renderer).
  cairo_surface_t* image() const;
  // Which backend, renderer and OpenGL version draw.
  std::string description() const;
  const View3dTimings& timings() const;

  struct Impl;

 private:
  explicit View3dRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slamlab::render
