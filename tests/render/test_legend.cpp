// One legend builder for both views: the same entries in the same order, the 2-D view with
// its particles, the 3-D view naming its solids and adding the ellipsoid and the true pose.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "render/legend.hpp"

namespace slamlab::render {
namespace {

std::vector<std::string> labels(const std::vector<LegendEntry>& entries) {
  std::vector<std::string> out;
  for (const LegendEntry& e : entries) out.push_back(e.label);
  return out;
}

Scene scene_with_one_estimate() {
  Scene scene;
  scene.has_truth = true;
  scene.sensor_range_m = 2.0;
  SceneEstimate e;
  e.filter = "pf";
  e.colour = filter_colour("pf", 0);
  e.particles = {PoseSample{}};
  e.landmarks = {SceneLandmarkEstimate{}};
  e.has_pose_cov = true;
  scene.estimates.push_back(e);
  return scene;
}

TEST(Legend, BothViewsListTheSameThingsInTheirWords) {
  const Scene scene = scene_with_one_estimate();
  EXPECT_EQ(labels(scene_legend(scene, ViewKind::k2d)),
            (std::vector<std::string>{"planned path, waypoints", "true trajectory, robot",
                                      "pf estimate", "pf particles", "true landmark",
                                      "estimated landmark", "sensor range", "observation"}));
  EXPECT_EQ(labels(scene_legend(scene, ViewKind::k3d)),
            (std::vector<std::string>{
                "planned path, waypoints", "true trajectory, robot", "pf estimate, robot",
                "true landmark (pillar)", "estimated landmark (disc)", "sensor range",
                "observation", "pose ellipsoid in (x, y, \u03b8)", "true pose in (x, y, \u03b8)"}));
}

TEST(Legend, BothViewsNameTentativeLandmarks) {
  Scene scene = scene_with_one_estimate();
  scene.show_rays = false;
  scene.estimates[0].provisional_m = {Eigen::Vector2d(1.0, 2.0)};
  const auto named = [](const std::vector<LegendEntry>& entries, const std::string& label) {
    for (const LegendEntry& e : entries) {
      if (e.label == label) return e.symbol == LegendEntry::Symbol::kRing;
    }
    return false;
  };
  EXPECT_TRUE(named(scene_legend(scene, ViewKind::k2d), "tentative landmark (not yet confirmed)"));
  EXPECT_TRUE(
      named(scene_legend(scene, ViewKind::k3d), "tentative landmark (ring, not yet confirmed)"));
  scene.estimates[0].provisional_m.clear();
  for (const LegendEntry& e : scene_legend(scene, ViewKind::k3d))
    EXPECT_NE(e.symbol, LegendEntry::Symbol::kRing) << e.label;
}

TEST(Legend, LeavesOutWhatTheSceneDoesNotShow) {
  Scene scene = scene_with_one_estimate();
  scene.has_truth = false;
  scene.show_rays = false;
  scene.estimates[0].landmarks.clear();
  scene.estimates[0].has_pose_cov = false;
  EXPECT_EQ(labels(scene_legend(scene, ViewKind::k3d)),
            (std::vector<std::string>{"planned path, waypoints", "pf estimate, robot",
                                      "true landmark (pillar)"}));
  EXPECT_FALSE(any_pose_ellipsoid(scene));
}

}  // namespace
}  // namespace slamlab::render
