#pragma once

// The solids of the 3-D view as triangles on the CPU: the vertex layout the shaders read,
// a mesh that remembers where each solid starts (for its screen box), and the shapes.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "render/style.hpp"

namespace slamlab::render::v3d {

struct Vertex {
  float position[3];
  float normal[3];
  float colour[4];  // straight alpha; the shader premultiplies
};

class Mesh {
 public:
  std::vector<Vertex> vertices;
  std::vector<std::size_t> object_starts;  // first vertex of each solid, for its screen box

  void begin_object() { object_starts.push_back(vertices.size()); }
  void clear() {
    vertices.clear();
    object_starts.clear();
  }
  void triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                const Rgba& colour, const Eigen::Vector3d& na, const Eigen::Vector3d& nb,
                const Eigen::Vector3d& nc) {
    push(a, na, colour);
    push(b, nb, colour);
    push(c, nc, colour);
  }
  // A lit triangle whose winding is made counter-clockwise seen from `outward`, so that
  // back-face culling of translucent solids works whatever order the caller used.
  void facet(const Eigen::Vector3d& a, Eigen::Vector3d b, Eigen::Vector3d c,
             const Eigen::Vector3d& outward, const Rgba& colour, Eigen::Vector3d na,
             Eigen::Vector3d nb, Eigen::Vector3d nc) {
    if ((b - a).cross(c - a).dot(outward) < 0) {
      std::swap(b, c);
      std::swap(nb, nc);
    }
    triangle(a, b, c, colour, na, nb, nc);
  }

 private:
  void push(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Rgba& c) {
    vertices.push_back(
        {{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())},
         {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())},
         {static_cast<float>(c.r), static_cast<float>(c.g), static_cast<float>(c.b),
          static_cast<float>(c.a)}});
  }
};

Eigen::Vector3d at(const Eigen::Vector2d& p, double z);

// A colour seen through alpha over the white floor, as an opaque colour: lines that cross
// (a trajectory over itself, the grid under a path) keep one colour.
Rgba over_floor(const Rgba& c, double alpha);
Rgba with_alpha(const Rgba& c, double alpha);
Rgba darker(const Rgba& c, double f);

std::vector<Eigen::Vector2d> ellipse_outline(const Eigen::Vector2d& c, double a, double b,
                                             double angle, int segments);

// A vertical cylinder from z0 to z1 with its top cap (the bottom stands on something).
void cylinder(Mesh& m, const Eigen::Vector2d& c, double radius, double z0, double z1,
              const Rgba& colour, int segments = 28, bool bottom = false);
// A box centred at c with half sizes (along heading, across, up), turned by yaw.
void box(Mesh& m, const Eigen::Vector3d& c, const Eigen::Vector3d& half, double yaw,
         const Rgba& colour);
// centre + a * u over the unit sphere; normals by the inverse transpose of a.
void ellipsoid(Mesh& m, const Eigen::Vector3d& centre, const Eigen::Matrix3d& a, const Rgba& colour,
               int rings = 24);

}  // namespace slamlab::render::v3d
