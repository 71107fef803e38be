#include "render/mesh.h"

#include <cmath>

namespace trackbench::render {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;

void push_vertex(Mesh& m, double px, double py, double pz, double nx, double ny, double nz) {
  for (double v : {px, py, pz, nx, ny, nz}) m.vertices.push_back(static_cast<float>(v));
}

std::uint32_t next_index(const Mesh& m) { return static_cast<std::uint32_t>(m.vertex_count()); }

}  // namespace

Mesh make_box() {
  Mesh m;
  // Each face has its own four vertices so the normals stay flat (no smoothing across edges).
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const std::uint32_t base = next_index(m);
      const double corners[4][2] = {{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}};
      for (const auto& c : corners) {
        double p[3], n[3] = {0, 0, 0};
        p[axis] = 0.5 * sign;
        p[u] = c[0];
        p[v] = c[1];
        n[axis] = sign;
        push_vertex(m, p[0], p[1], p[2], n[0], n[1], n[2]);
      }
      // (u, v, axis) is right-handed, so u -> v winds counter-clockwise seen from +axis.
      if (sign > 0) m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
      else m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
    }
  }
  return m;
}

Mesh make_cylinder(int segments) {
  Mesh m;
  // Side: a ring of vertices at each end with radial normals.
  for (int i = 0; i <= segments; ++i) {
    const double a = kTwoPi * i / segments, c = std::cos(a), s = std::sin(a);
    push_vertex(m, c, s, -0.5, c, s, 0);
    push_vertex(m, c, s, 0.5, c, s, 0);
  }
  for (int i = 0; i < segments; ++i) {
    const auto b = static_cast<std::uint32_t>(2 * i);
    m.indices.insert(m.indices.end(), {b, b + 2, b + 3, b, b + 3, b + 1});
  }
  // Caps: a fan around a centre vertex with an axial normal.
  for (int sign : {-1, 1}) {
    const std::uint32_t centre = next_index(m);
    push_vertex(m, 0, 0, 0.5 * sign, 0, 0, sign);
    for (int i = 0; i <= segments; ++i) {
      const double a = kTwoPi * i / segments;
      push_vertex(m, std::cos(a), std::sin(a), 0.5 * sign, 0, 0, sign);
    }
    for (int i = 0; i < segments; ++i) {
      const auto k = centre + 1 + static_cast<std::uint32_t>(i);
      if (sign > 0) m.indices.insert(m.indices.end(), {centre, k, k + 1});
      else m.indices.insert(m.indices.end(), {centre, k + 1, k});
    }
  }
  return m;
}

Mesh make_sphere(int rings, int segments) {
  Mesh m;
  for (int r = 0; r <= rings; ++r) {
    const double polar = kTwoPi / 2.0 * r / rings;  // 0 at +z, pi at -z
    for (int s = 0; s <= segments; ++s) {
      const double a = kTwoPi * s / segments;
      const double x = std::sin(polar) * std::cos(a), y = std::sin(polar) * std::sin(a), z = std::cos(polar);
      push_vertex(m, x, y, z, x, y, z);
    }
  }
  const auto row = static_cast<std::uint32_t>(segments + 1);
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const std::uint32_t a = static_cast<std::uint32_t>(r) * row + static_cast<std::uint32_t>(s);
      const std::uint32_t b = a + row;
      m.indices.insert(m.indices.end(), {a, b, b + 1, a, b + 1, a + 1});
    }
  }
  return m;
}

Mesh fitted_mesh(const TriangleMesh& mesh) {
  Mesh m;
  const Eigen::AlignedBox3d bounds = mesh.bounds();
  const Eigen::Vector3d centre = bounds.center();
  const Eigen::Vector3d extent = (bounds.sizes().array() > 0.0).select(bounds.sizes(), 1.0);
  const auto fitted = [&](std::uint32_t i) {
    return Eigen::Vector3d((mesh.vertices[i].cast<double>() - centre).cwiseQuotient(extent));
  };
  m.vertices.reserve(mesh.triangles.size() * 18);
  m.indices.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = fitted(t[0]), b = fitted(t[1]), c = fitted(t[2]);
    Eigen::Vector3d n = (b - a).cross(c - a);
    // A degenerate triangle covers no pixel; any unit normal keeps the shader finite.
    n = n.norm() > 0.0 ? n.normalized() : Eigen::Vector3d::UnitZ();
    for (const auto* p : {&a, &b, &c}) {
      m.indices.push_back(next_index(m));
      push_vertex(m, p->x(), p->y(), p->z(), n.x(), n.y(), n.z());
    }
  }
  return m;
}

}  // namespace trackbench::render
