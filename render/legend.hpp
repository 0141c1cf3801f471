#pragma once

// The legend of a scene, built once for both views: the same entries in the same order,
// with the words each view needs (the 3-D view names its solids and adds the ellipsoid).

#include <vector>

#include "render/plot.hpp"
#include "render/scene.hpp"

namespace slamlab::render {

std::vector<LegendEntry> scene_legend(const Scene& scene, ViewKind view);

// Whether any estimate of the scene has a pose covariance to draw as an ellipsoid.
bool any_pose_ellipsoid(const Scene& scene);

}  // namespace slamlab::render
