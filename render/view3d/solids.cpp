#include "render/view3d/solids.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace slamlab::render::v3d {

namespace {

// Segments of a circle of radius_m around `centre` that keep the polygon within a third of
// a pixel of the circle on screen: a far pillar needs 12, a near ellipsoid 40. Fewer
// triangles are what makes llvmpipe faster here (bench/README.md, "3-D view").
int segments_for(const Camera3d& camera, const Eigen::Vector3d& centre, double radius_m, int lo,
                 int hi) {
  const double depth = -(camera.view * centre.homogeneous()).z();
  if (!(depth > 0)) return hi;
  const double radius_px = radius_m * camera.projection(1, 1) * 0.5 * camera.height_px / depth;
  const double tolerance_px = 1.0 / 3.0;
  if (!(radius_px > tolerance_px)) return lo;
  const double n = std::ceil(M_PI / std::acos(1.0 - tolerance_px / radius_px));
  return static_cast<int>(std::clamp(n, static_cast<double>(lo), static_cast<double>(hi)));
}

// A robot as a short cylinder; `scale` sets its radius and height apart from the other
// robot's, so that two robots at about the same pose show both tops instead of fighting
// over the same depth.
void robot(Geometry& g, const Camera3d& camera, const Pose2& pose, const View3dSizes& s,
           double radius_scale, double height_scale, const Rgba& body, const Rgba& marker) {
  const Eigen::Vector2d c = pose.head<2>();
  const double radius = radius_scale * s.robot_radius_m, height = height_scale * s.robot_height_m;
  cylinder(g.solids, c, radius, 0.0, height, body,
           segments_for(camera, at(c, height), radius, 12, 40));
  // Heading marker: a bar across the top from the centre beyond the rim (as the 2-D
  // heading line), in a colour that stands out from both body and floor.
  const double length = 1.75 * s.robot_radius_m, thick = 0.34 * s.robot_radius_m;
  const Eigen::Vector2d d(std::cos(pose.z()), std::sin(pose.z()));
  box(g.solids, at(c + d * length / 2, height + 0.12 * thick),
      Eigen::Vector3d(length / 2, thick / 2, 0.25 * thick), pose.z(), marker);
}

}  // namespace

// Fills g (its vectors keep their capacity from frame to frame: no allocation, no page
// faults in the steady state).
void build(const Scene& scene, const View3dSettings& settings, const Camera3d& camera,
           Geometry& g) {
  const View3dSizes s = view3d_sizes(scene);
  g.solids.clear();
  g.discs.clear();
  g.translucent.clear();

  // Solids: pillars, robots, stems and true-pose markers.
  for (const Landmark& l : scene.true_landmarks) {
    const Eigen::Vector2d c(l.x_m, l.y_m);
    cylinder(g.solids, c, s.pillar_radius_m, 0.0, s.pillar_height_m, colours::kLandmark,
             segments_for(camera, at(c, s.pillar_height_m), s.pillar_radius_m, 12, 40));
  }
  // The true robot wider and lower, the estimate inside it and taller (as the 2-D frames
  // draw a hollow true robot around the filled estimate).
  if (scene.has_truth)
    robot(g, camera, scene.true_pose, s, 1.0, 0.8, colours::kTruth, Rgba::hex(0xf5f5f5));
  for (std::size_t i = 0; i < scene.estimates.size(); ++i) {
    const SceneEstimate& e = scene.estimates[i];
    if (e.trajectory_m.empty()) continue;
    const Rgba body = e.diverged ? colours::kDiverged : e.colour;
    robot(g, camera, e.pose, s, 0.8, 1.0, body, Rgba::hex(0xf5f5f5));
    Eigen::Vector3d centre;
    Eigen::Matrix3d axes;
    if (!pose_ellipsoid(scene, settings, i, &centre, &axes)) continue;
    // The stem marks the estimated heading's level (zero of the heading axis).
    cylinder(g.solids, e.pose.head<2>(), 0.07 * s.robot_radius_m, s.robot_height_m, centre.z(),
             darker(body, 0.8), 8);
    const double r = 0.16 * s.robot_radius_m;
    const Eigen::Matrix3d dot = Eigen::Matrix3d::Identity() * r;
    const int dot_rings = std::max(4, segments_for(camera, centre, r, 8, 24) / 2);
    ellipsoid(g.solids, centre, dot, darker(body, 0.8), dot_rings);
    if (scene.has_truth) {
      // The true pose in the same (x, y, heading) space: inside the ellipsoid when the
      // filter's uncertainty covers its error.
      const double dh = std::remainder(scene.true_pose.z() - e.pose.z(), 2 * M_PI);
      const Eigen::Vector3d truth(scene.true_pose.x(), scene.true_pose.y(),
                                  centre.z() + dh * settings.heading_scale_m_per_rad);
      ellipsoid(g.solids, truth, Eigen::Matrix3d::Identity() * 1.6 * r, colours::kTruth,
                std::max(4, segments_for(camera, truth, 1.6 * r, 8, 24) / 2));
    }
  }
  // Translucent: estimated landmarks as discs, then the ellipsoids.
  for (const SceneEstimate& e : scene.estimates) {
    for (const SceneLandmarkEstimate& l : e.landmarks) {
      // Front faces only, as opaque as the top and bottom faces of the 0.6 disc drawn before
      // (1 - 0.4^2): the same look at half the triangles.
      cylinder(g.discs, l.mean_m, s.landmark_disc_radius_m, 0.0, s.landmark_disc_height_m,
               with_alpha(e.colour, 0.84),
               segments_for(camera, at(l.mean_m, s.landmark_disc_height_m),
                            s.landmark_disc_radius_m, 12, 40),
               true);
    }
  }
  for (std::size_t i = 0; i < scene.estimates.size(); ++i) {
    Eigen::Vector3d centre;
    Eigen::Matrix3d axes;
    if (scene.estimates[i].trajectory_m.empty() ||
        !pose_ellipsoid(scene, settings, i, &centre, &axes))
      continue;
    // Rings around the largest semi-axis: half the segments of a circle that size.
    const double largest_m = std::max({axes.col(0).norm(), axes.col(1).norm(), axes.col(2).norm()});
    const int rings = (segments_for(camera, centre, largest_m, 12, 64) + 1) / 2;
    ellipsoid(g.translucent, centre, axes, with_alpha(scene.estimates[i].colour, 0.32), rings);
  }
}

}  // namespace slamlab::render::v3d
