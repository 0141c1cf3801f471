#pragma once

// What to draw, independent of how: built from the run record once per frame or figure
// and read by both views, the Cairo 2-D one and the OpenGL 3-D one. Positions in metres.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "record/run_record.hpp"
#include "render/style.hpp"
#include "render/view.hpp"

namespace slamlab::render {

// The two views that draw a Scene: the 2-D map (Cairo) and the 3-D perspective (OpenGL).
enum class ViewKind { k2d, k3d };
constexpr std::size_t kViewKinds = 2;

// The n-sigma ellipse of a 2-D Gaussian, axes already scaled by sigma * magnification.
struct Ellipse {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double semi_major_m = 0.0;
  double semi_minor_m = 0.0;
  double angle_rad = 0.0;  // of the major axis, from +x
};
Ellipse covariance_ellipse(const Eigen::Vector2d& center_m, const Eigen::Matrix2d& cov_m2,
                           double sigma, double magnification = 1.0);

struct SceneLandmarkEstimate {
  int id = 0;
  Eigen::Vector2d mean_m = Eigen::Vector2d::Zero();
  Ellipse ellipse;
};

// One estimator's state as it is drawn.
struct SceneEstimate {
  std::string filter;
  Rgba colour;
  std::vector<Eigen::Vector2d> trajectory_m;  // estimated positions so far
  Pose2 pose = Pose2::Zero();
  Ellipse pose_ellipse;
  bool has_pose_ellipse = false;
  // The full pose covariance in (x_m, y_m, heading_rad), which only the 3-D view draws (as
  // an ellipsoid); has_pose_cov false when the record has none at this step.
  Eigen::Matrix3d pose_cov = Eigen::Matrix3d::Zero();
  bool has_pose_cov = false;
  std::vector<SceneLandmarkEstimate> landmarks;
  // Tentative landmarks outside the state: drawn small and hollow, without an ellipse.
  std::vector<Eigen::Vector2d> provisional_m;
  // Particle filters: the particles recorded at (or latest before) this step.
  std::vector<PoseSample> particles;
  bool diverged = false;  // at or after the divergence step
  std::string status_text;
  int track_index = -1;  // into the record's filters; -1 when not from a record
};

struct Scene {
  std::string title;      // scenario, filter
  std::string subtitle;   // step and time
  WorldBounds workspace;  // what the view is fitted to (constant over a run)

  std::vector<Landmark> true_landmarks;
  std::vector<Eigen::Vector2d> waypoints_m;
  bool has_truth = true;
  std::vector<Eigen::Vector2d> true_trajectory_m;
  Pose2 true_pose = Pose2::Zero();
  // Sparse reference positions (GPS) up to this step, in the map frame, and their legend.
  std::vector<Eigen::Vector2d> reference_points_m;
  std::string reference_label;
  double sensor_range_m = 0.0;                // 0: not drawn
  std::vector<Eigen::Vector2d> ray_origin_m;  // sighting rays of this step
  std::vector<Eigen::Vector2d> ray_end_m;

  std::vector<SceneEstimate> estimates;  // one for a frame, all filters for a comparison
  double ellipse_sigma = 3.0;
  double ellipse_magnification = 1.0;
  bool show_rays = true;
  bool show_sensor = true;
  int step = 0;
  double t_s = 0.0;
  std::vector<std::string> info_lines;  // short facts for the side panel
  // The record whose paths the trajectories above are prefixes of (null: not from one), so
  // a painter can simplify each path once per run and draw any frame's prefix of it.
  const RunRecord* source = nullptr;
};

struct SceneOptions {
  double ellipse_sigma = 3.0;
  double ellipse_magnification = 1.0;
};

// Everything a frame of the run ever shows (landmarks, waypoints, true path, estimated
// paths, sensor range around the truth), so the view stays still over the animation.
WorldBounds run_workspace(const RunRecord& record, bool include_sensor = true);

// The scene of filter `filter_index` at `step` (clamped to the steps that filter ran).
Scene frame_scene(const RunRecord& record, int filter_index, int step, const SceneOptions& options);
// The same with the run's workspace computed once by the caller (run_workspace(record)):
// a frame's cost then does not grow with the record's length.
Scene frame_scene(const RunRecord& record, int filter_index, int step, const SceneOptions& options,
                  const WorldBounds& workspace);

// The final state of the given filters in one scene (one filter: its figure; several: the
// comparison). Rays and sensor circle are left out: the figure is about the result.
Scene final_scene(const RunRecord& record, const std::vector<int>& filter_indices,
                  const SceneOptions& options);

// Steps at which frames are drawn for a filter that ran `steps_run` steps: every K-th from 0
// (K = every_steps, or chosen for about target_frames frames), always including the last.
std::vector<int> frame_steps(int steps_run, int every_steps, int target_frames = 200);

// Steps the filter produced an estimate for (its mean vector length, at most the record's).
int steps_run(const RunRecord& record, const FilterTrack& track);

}  // namespace slamlab::render
