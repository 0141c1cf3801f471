#include "render/view3d/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace slamlab::render::v3d {

Eigen::Vector3d at(const Eigen::Vector2d& p, double z) { return {p.x(), p.y(), z}; }

// A colour seen through alpha over the white floor, as an opaque colour: lines that cross
// (a trajectory over itself, the grid under a path) keep one colour.
Rgba over_floor(const Rgba& c, double alpha) {
  const Rgba& f = colours::kBackground;
  return {c.r * alpha + f.r * (1 - alpha), c.g * alpha + f.g * (1 - alpha),
          c.b * alpha + f.b * (1 - alpha), 1.0};
}
Rgba with_alpha(const Rgba& c, double alpha) { return {c.r, c.g, c.b, alpha}; }
Rgba darker(const Rgba& c, double f) { return {c.r * f, c.g * f, c.b * f, c.a}; }

std::vector<Eigen::Vector2d> ellipse_outline(const Eigen::Vector2d& c, double a, double b,
                                             double angle, int segments) {
  std::vector<Eigen::Vector2d> out;
  const Eigen::Rotation2Dd r(angle);
  for (int i = 0; i < segments; ++i) {
    const double t = 2 * M_PI * i / segments;
    out.push_back(c + r * Eigen::Vector2d(a * std::cos(t), b * std::sin(t)));
  }
  return out;
}

// A vertical cylinder from z0 to z1 with its top cap (the bottom stands on something).
void cylinder(Mesh& m, const Eigen::Vector2d& c, double radius, double z0, double z1,
              const Rgba& colour, int segments, bool bottom) {
  m.begin_object();
  for (int i = 0; i < segments; ++i) {
    const double t0 = 2 * M_PI * i / segments, t1 = 2 * M_PI * (i + 1) / segments;
    const Eigen::Vector3d n0(std::cos(t0), std::sin(t0), 0), n1(std::cos(t1), std::sin(t1), 0);
    const Eigen::Vector3d p0 = at(c, z0) + radius * n0, p1 = at(c, z0) + radius * n1;
    const Eigen::Vector3d q0 = at(c, z1) + radius * n0, q1 = at(c, z1) + radius * n1;
    m.facet(p0, p1, q1, n0 + n1, colour, n0, n1, n1);
    m.facet(p0, q1, q0, n0 + n1, colour, n0, n1, n0);
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    m.facet(at(c, z1), q0, q1, up, colour, up, up, up);
    if (bottom) m.facet(at(c, z0), p0, p1, -up, colour, -up, -up, -up);
  }
}

// A box centred at c with half sizes (along heading, across, up), turned by yaw.
void box(Mesh& m, const Eigen::Vector3d& c, const Eigen::Vector3d& half, double yaw,
         const Rgba& colour) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.begin_object();
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n(axis) = sign;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      Eigen::Vector3d corner[4];
      const int su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3d local = n.cwiseProduct(half);
        local(u) = su[k] * half(u);
        local(v) = sv[k] * half(v);
        corner[k] = c + r * local;
      }
      const Eigen::Vector3d nw = r * n;
      m.facet(corner[0], corner[1], corner[2], nw, colour, nw, nw, nw);
      m.facet(corner[0], corner[2], corner[3], nw, colour, nw, nw, nw);
    }
  }
}

// centre + a * u over the unit sphere; normals by the inverse transpose of a.
void ellipsoid(Mesh& m, const Eigen::Vector3d& centre, const Eigen::Matrix3d& a, const Rgba& colour,
               int rings) {
  const Eigen::Matrix3d normal_map = a.inverse().transpose();
  m.begin_object();
  auto point = [&](int i, int j, Eigen::Vector3d* p, Eigen::Vector3d* n) {
    const double polar = M_PI * i / rings, azimuth = M_PI * j / rings;
    const Eigen::Vector3d u(std::sin(polar) * std::cos(azimuth),
                            std::sin(polar) * std::sin(azimuth), std::cos(polar));
    *p = centre + a * u;
    *n = (normal_map * u).normalized();
  };
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < 2 * rings; ++j) {
      Eigen::Vector3d p00, p01, p10, p11, n00, n01, n10, n11;
      point(i, j, &p00, &n00);
      point(i, j + 1, &p01, &n01);
      point(i + 1, j, &p10, &n10);
      point(i + 1, j + 1, &p11, &n11);
      const Eigen::Vector3d outward = (p00 + p01 + p10 + p11) / 4 - centre;
      if (i > 0) m.facet(p00, p10, p01, outward, colour, n00, n10, n01);
      if (i + 1 < rings) m.facet(p01, p10, p11, outward, colour, n01, n10, n11);
    }
  }
}

}  // namespace slamlab::render::v3d
