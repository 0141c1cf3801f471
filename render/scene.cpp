#include "render/scene.hpp"
#include "core/estimator_registry.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace slamlab::render {

Ellipse covariance_ellipse(const Eigen::Vector2d& center_m, const Eigen::Matrix2d& cov_m2,
                           double sigma, double magnification) {
  Ellipse ellipse;
  ellipse.center_m = center_m;
  const Eigen::Matrix2d symmetric = 0.5 * (cov_m2 + cov_m2.transpose());
  if (!symmetric.allFinite()) return ellipse;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(symmetric);
  // Ascending eigenvalues; negative ones (numerical noise) are drawn as zero.
  const Eigen::Vector2d values = solver.eigenvalues().cwiseMax(0.0);
  const Eigen::Vector2d major = solver.eigenvectors().col(1);
  const double factor = sigma * magnification;
  ellipse.semi_major_m = factor * std::sqrt(values(1));
  ellipse.semi_minor_m = factor * std::sqrt(values(0));
  ellipse.angle_rad = std::atan2(major.y(), major.x());
  return ellipse;
}

int steps_run(const RunRecord& record, const FilterTrack& track) {
  return static_cast<int>(std::min<std::size_t>(track.mean.size(), record.t_s.size()));
}

std::vector<int> frame_steps(int steps_run_count, int every_steps, int target_frames) {
  std::vector<int> steps;
  if (steps_run_count <= 0) return steps;
  int every = every_steps;
  if (every <= 0) {
    every = std::max(1, static_cast<int>(std::lround(static_cast<double>(steps_run_count) /
                                                     std::max(1, target_frames))));
  }
  for (int step = 0; step < steps_run_count; step += every) steps.push_back(step);
  if (steps.back() != steps_run_count - 1) steps.push_back(steps_run_count - 1);
  return steps;
}

WorldBounds run_workspace(const RunRecord& record, bool include_sensor) {
  WorldBounds bounds;
  for (const Landmark& landmark : record.true_landmarks)
    bounds.include({landmark.x_m, landmark.y_m});
  for (const Eigen::Vector2d& waypoint : record.waypoints_m) bounds.include(waypoint);
  if (record.has_truth) {
    for (const Pose2& pose : record.true_pose) bounds.include(pose.head<2>());
  }
  for (const PositionFix& f : record.reference_fixes_drawn) bounds.include(f.position_m);
  WorldBounds core = bounds;
  // Estimates are included only where they stay near the workspace: a diverged filter
  // flying off must not shrink everything else to a dot.
  const double span_m = core.empty ? 1.0 : std::max({core.width_m(), core.height_m(), 1.0});
  auto include_if_near = [&](const Eigen::Vector2d& p) {
    if (core.empty || (p.x() > core.min_x_m - span_m && p.x() < core.max_x_m + span_m &&
                       p.y() > core.min_y_m - span_m && p.y() < core.max_y_m + span_m)) {
      bounds.include(p);
    }
  };
  for (const FilterTrack& track : record.filters) {
    for (const Pose2& mean : track.mean) include_if_near(mean.head<2>());
    // The final map too: landmarks a SLAM filter started from clutter can lie beyond every
    // true landmark and waypoint, and a figure that cuts them off hides what went wrong.
    if (!track.snapshots.empty()) {
      for (const LandmarkEstimate& l : track.snapshots.back().landmarks) include_if_near(l.mean_m);
    }
  }
  // The sensor circle around the true robot is part of what is shown, but only up to a
  // third of the span: a long-range sensor would otherwise dwarf the workspace.
  if (include_sensor && record.has_truth && record.sensor_max_range_m > 0 &&
      !record.true_pose.empty()) {
    const double radius_m = std::min(record.sensor_max_range_m, span_m / 3.0);
    WorldBounds grown = bounds;
    for (const Pose2& pose : record.true_pose) grown.include_circle(pose.head<2>(), radius_m);
    bounds = grown;
  }
  return bounds;
}

namespace {

// " (slam)" after a scenario name; a run's own title says its mode already.
std::string mode_suffix(const RunRecord& record) {
  return record.title.empty() ? " (" + std::string(problem_name(record.problem)) + ")" : "";
}

std::string format_time(double t_s) {
  char text[64];
  std::snprintf(text, sizeof text, "%.2f s", t_s);
  return text;
}

SceneEstimate make_estimate(const RunRecord& record, const FilterTrack& track, int filter_index,
                            int step, const SceneOptions& options) {
  SceneEstimate estimate;
  estimate.filter = track.name;
  estimate.colour = filter_colour(track.name, filter_index);
  estimate.track_index = filter_index;
  const int last = steps_run(record, track) - 1;
  if (last < 0) return estimate;
  const int k = std::clamp(step, 0, last);
  estimate.trajectory_m.reserve(static_cast<std::size_t>(k) + 1);
  for (int i = 0; i <= k; ++i)
    estimate.trajectory_m.push_back(track.mean[static_cast<std::size_t>(i)].head<2>());
  estimate.pose = track.mean[static_cast<std::size_t>(k)];
  if (static_cast<std::size_t>(k) < track.pose_cov.size()) {
    const Eigen::Matrix2d cov = track.pose_cov[static_cast<std::size_t>(k)].topLeftCorner<2, 2>();
    if (cov.allFinite() && cov.trace() > 0) {
      estimate.pose_ellipse = covariance_ellipse(
          estimate.pose.head<2>(), cov, options.ellipse_sigma, options.ellipse_magnification);
      estimate.has_pose_ellipse = true;
    }
    const Eigen::Matrix3d& full = track.pose_cov[static_cast<std::size_t>(k)];
    if (full.allFinite() && full.trace() > 0) {
      estimate.pose_cov = full;
      estimate.has_pose_cov = true;
    }
  }
  if (const LandmarkSnapshot* snapshot = slamlab::snapshot_at(track, k)) {
    for (const LandmarkEstimate& landmark : snapshot->landmarks) {
      SceneLandmarkEstimate drawn;
      drawn.id = landmark.id;
      drawn.mean_m = landmark.mean_m;
      drawn.ellipse = covariance_ellipse(landmark.mean_m, landmark.cov_m2, options.ellipse_sigma,
                                         options.ellipse_magnification);
      estimate.landmarks.push_back(drawn);
    }
    for (const LandmarkEstimate& t : snapshot->provisional)
      estimate.provisional_m.push_back(t.mean_m);
  }
  if (const SampleSnapshot* samples = slamlab::samples_at(track, k))
    estimate.particles = samples->samples;
  estimate.diverged = track.status == TrackStatus::kDiverged && track.diverged_step >= 0 &&
                      k >= std::min(track.diverged_step, last);
  if (track.status == TrackStatus::kDiverged) {
    estimate.status_text = "diverged at step " + std::to_string(track.diverged_step) +
                           (track.reason.empty() ? "" : ": " + track.reason);
  }
  return estimate;
}

void fill_common(const RunRecord& record, const SceneOptions& options, const WorldBounds& workspace,
                 Scene* scene) {
  scene->source = &record;
  scene->workspace = workspace;
  scene->true_landmarks = record.true_landmarks;
  scene->waypoints_m = record.waypoints_m;
  scene->has_truth = record.has_truth && !record.true_pose.empty();
  scene->sensor_range_m = record.sensor_max_range_m;
  scene->ellipse_sigma = options.ellipse_sigma;
  scene->ellipse_magnification = options.ellipse_magnification;
}

void fill_truth(const RunRecord& record, int k, Scene* scene) {
  if (!record.reference_fixes_drawn.empty() && !record.t_s.empty()) {
    const double t_s = record.t_s[static_cast<std::size_t>(
        std::clamp(k, 0, static_cast<int>(record.t_s.size()) - 1))];
    for (const PositionFix& f : record.reference_fixes_drawn)
      if (f.t_s <= t_s) scene->reference_points_m.push_back(f.position_m);
    scene->reference_label = record.reference_label;
  }
  if (!scene->has_truth) return;
  const int last = std::min<int>(k, static_cast<int>(record.true_pose.size()) - 1);
  for (int i = 0; i <= last; ++i)
    scene->true_trajectory_m.push_back(record.true_pose[static_cast<std::size_t>(i)].head<2>());
  scene->true_pose = record.true_pose[static_cast<std::size_t>(last)];
}

}  // namespace

Scene frame_scene(const RunRecord& record, int filter_index, int step,
                  const SceneOptions& options) {
  return frame_scene(record, filter_index, step, options, run_workspace(record));
}

Scene frame_scene(const RunRecord& record, int filter_index, int step, const SceneOptions& options,
                  const WorldBounds& workspace) {
  Scene scene;
  fill_common(record, options, workspace, &scene);
  const FilterTrack& track = record.filters.at(static_cast<std::size_t>(filter_index));
  const int last = std::max(0, steps_run(record, track) - 1);
  const int k = std::clamp(step, 0, last);
  scene.step = k;
  scene.t_s = static_cast<std::size_t>(k) < record.t_s.size()
                  ? record.t_s[static_cast<std::size_t>(k)]
                  : 0.0;
  scene.title = display_title(record) + " \u2014 " + track.name + mode_suffix(record);
  scene.subtitle = "step " + std::to_string(k) + " of " + std::to_string(record.step_count() - 1) +
                   ",  t = " + format_time(scene.t_s);
  fill_truth(record, k, &scene);
  scene.estimates.push_back(make_estimate(record, track, filter_index, k, options));
  const SceneEstimate& estimate = scene.estimates.front();
  char line[96];
  if (scene.has_truth) {
    std::snprintf(line, sizeof line, "position error  %.3f m",
                  (estimate.pose.head<2>() - scene.true_pose.head<2>()).norm());
    scene.info_lines.push_back(line);
  }
  if (record.problem == Problem::kSlam) {
    // More estimates than true landmarks (clutter, duplicates) would read "10 of 6".
    std::snprintf(line, sizeof line,
                  estimate.landmarks.size() > record.true_landmarks.size()
                      ? "landmarks mapped  %zu (%zu true ones)"
                      : "landmarks mapped  %zu of %zu",
                  estimate.landmarks.size(), record.true_landmarks.size());
    scene.info_lines.push_back(line);
  }
  if (static_cast<std::size_t>(k) < record.scan.size()) {
    // A simulated run knows which sightings were clutter: say so, or the count reads as
    // more landmarks in view than there are.
    std::size_t clutter = 0;
    if (static_cast<std::size_t>(k) < record.scan_truth.size()) {
      for (const SightingTruth& t : record.scan_truth[static_cast<std::size_t>(k)])
        clutter += t.clutter ? 1 : 0;
    }
    const std::size_t sightings = record.scan[static_cast<std::size_t>(k)].size();
    if (clutter > 0) {
      std::snprintf(line, sizeof line, "sightings now  %zu (%zu clutter)", sightings, clutter);
    } else {
      std::snprintf(line, sizeof line, "landmarks seen now  %zu", sightings);
    }
    scene.info_lines.push_back(line);
  }

  // Rays: what the sensor measured at this step, drawn from the true pose (or from the
  // estimate when there is no truth, as in a replay without ground truth at this step).
  if (static_cast<std::size_t>(k) < record.scan.size()) {
    const Pose2 from = scene.has_truth ? scene.true_pose : scene.estimates.front().pose;
    for (const Sighting& z : record.scan[static_cast<std::size_t>(k)]) {
      const double angle = from.z() + z.bearing_rad;
      scene.ray_origin_m.push_back(from.head<2>());
      scene.ray_end_m.push_back(from.head<2>() +
                                z.range_m * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    }
  }
  return scene;
}

Scene final_scene(const RunRecord& record, const std::vector<int>& filter_indices,
                  const SceneOptions& options) {
  Scene scene;
  fill_common(record, options, run_workspace(record, false), &scene);
  scene.show_rays = false;
  scene.show_sensor = false;
  const int k = std::max(0, record.step_count() - 1);
  scene.step = k;
  scene.t_s = record.t_s.empty() ? 0.0 : record.t_s.back();
  std::string names;
  for (int index : filter_indices) {
    const FilterTrack& track = record.filters.at(static_cast<std::size_t>(index));
    names += (names.empty() ? "" : ", ") + track.name;
    scene.estimates.push_back(make_estimate(record, track, index, k, options));
  }
  scene.title = display_title(record) + " \u2014 " +
                (filter_indices.size() > 1 ? "comparison: " : "") + names + mode_suffix(record);
  scene.subtitle = "final state, step " + std::to_string(k) + ",  t = " + format_time(scene.t_s);
  fill_truth(record, k, &scene);
  return scene;
}

}  // namespace slamlab::render
