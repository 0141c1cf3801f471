#pragma once

// The solids of a 3-D frame (pillars, robots, stems, true-pose dots, landmark discs, pose
// ellipsoids) as meshes, tessellated as finely as the camera needs.

#include "render/scene.hpp"
#include "render/view3d.hpp"
#include "render/view3d/mesh.hpp"

namespace slamlab::render::v3d {

// What OpenGL draws: opaque solids, then translucent ones.
struct Geometry {
  Mesh solids;       // opaque, depth tested
  Mesh discs;        // translucent flat discs: blended, depth tested, not written, front faces
  Mesh translucent;  // blended, depth tested, not written; back faces then front faces
};

// Fills g (its vectors keep their capacity from frame to frame: no allocation, no page
// faults in the steady state).
void build(const Scene& scene, const View3dSettings& settings, const Camera3d& camera, Geometry& g);

}  // namespace slamlab::render::v3d
