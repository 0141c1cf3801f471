#include "render/legend.hpp"

#include "render/style.hpp"

namespace slamlab::render {

bool any_pose_ellipsoid(const Scene& scene) {
  for (const SceneEstimate& e : scene.estimates) {
    if (e.has_pose_cov) return true;
  }
  return false;
}

std::vector<LegendEntry> scene_legend(const Scene& scene, ViewKind view) {
  const bool solid = view == ViewKind::k3d;
  // One estimator: its colour; several: neutral ink for what they share.
  const Rgba shared = scene.estimates.size() == 1 ? scene.estimates[0].colour : colours::kInk;
  std::vector<LegendEntry> entries;
  if (!scene.waypoints_m.empty() || scene.reference_points_m.empty())
    entries.push_back({"planned path, waypoints", colours::kPlanned, LegendEntry::Symbol::kDashed});
  if (scene.has_truth)
    entries.push_back({"true trajectory, robot", colours::kTruth, LegendEntry::Symbol::kLine});
  if (!scene.reference_points_m.empty() && !solid)
    entries.push_back({scene.reference_label, colours::kTruth, LegendEntry::Symbol::kRing});
  for (std::size_t i = 0; i < scene.estimates.size(); ++i) {
    const SceneEstimate& e = scene.estimates[i];
    entries.push_back({e.filter + (solid ? " estimate, robot" : " estimate"), e.colour,
                       LegendEntry::Symbol::kLine});
    // The 2-D view dashes the paths of several estimators (draw_scene.cpp).
    if (!solid && scene.estimates.size() > 1)
      entries.back().dash = series_dash(static_cast<int>(i));
  }
  if (!solid) {
    for (const SceneEstimate& e : scene.estimates) {
      if (!e.particles.empty())
        entries.push_back({e.filter + " particles", e.colour, LegendEntry::Symbol::kPoint});
    }
  }
  if (!scene.true_landmarks.empty() || scene.reference_points_m.empty())
    entries.push_back({solid ? "true landmark (pillar)" : "true landmark", colours::kLandmark,
                       LegendEntry::Symbol::kSquare});
  bool any_map = false;
  for (const SceneEstimate& e : scene.estimates) any_map = any_map || !e.landmarks.empty();
  if (any_map) {
    entries.push_back({solid ? "estimated landmark (disc)" : "estimated landmark", shared,
                       LegendEntry::Symbol::kCircle});
  }
  bool any_tentative = false;
  for (const SceneEstimate& e : scene.estimates) {
    any_tentative = any_tentative || !e.provisional_m.empty();
  }
  if (any_tentative) {
    entries.push_back({solid ? "tentative landmark (ring, not yet confirmed)"
                             : "tentative landmark (not yet confirmed)",
                       shared, LegendEntry::Symbol::kRing});
  }
  if (scene.show_sensor && scene.has_truth && scene.sensor_range_m > 0) {
    entries.push_back({"sensor range", colours::kSensor, LegendEntry::Symbol::kCircle});
  }
  if (scene.show_rays) entries.push_back({"observation", colours::kRay, LegendEntry::Symbol::kRay});
  if (solid && any_pose_ellipsoid(scene)) {
    entries.push_back({"pose ellipsoid in (x, y, \u03b8)", shared, LegendEntry::Symbol::kBand});
    if (scene.has_truth)
      entries.push_back(
          {"true pose in (x, y, \u03b8)", colours::kTruth, LegendEntry::Symbol::kPoint});
  }
  return entries;
}

}  // namespace slamlab::render
