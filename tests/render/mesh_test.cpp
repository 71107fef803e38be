#include "render/mesh.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace trackbench::render {
namespace {

// Every triangle must face outwards (counter-clockwise seen from outside): its geometric
// normal points away from the centre of a convex, origin-centred primitive.
void expect_outward(const Mesh& m, const char* name) {
  ASSERT_EQ(m.indices.size() % 3, 0u) << name;
  auto p = [&](std::uint32_t i) {
    return Eigen::Vector3d(m.vertices[6 * i], m.vertices[6 * i + 1], m.vertices[6 * i + 2]);
  };
  int inward = 0;
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const Eigen::Vector3d a = p(m.indices[t]), b = p(m.indices[t + 1]), c = p(m.indices[t + 2]);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-12) continue;  // degenerate at the sphere's poles
    if (n.dot((a + b + c) / 3.0) <= 0.0) ++inward;
  }
  EXPECT_EQ(inward, 0) << name;
}

TEST(Mesh, PrimitivesFaceOutwards) {
  expect_outward(make_box(), "box");
  expect_outward(make_cylinder(24), "cylinder");
  expect_outward(make_sphere(8, 16), "sphere");
}

TEST(Mesh, CylinderHasUnitRadiusAndLengthAlongZ) {
  const Mesh m = make_cylinder(16);
  double max_r = 0.0, max_z = 0.0;
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    const double x = m.vertices[6 * i], y = m.vertices[6 * i + 1], z = m.vertices[6 * i + 2];
    max_r = std::max(max_r, std::hypot(x, y));
    max_z = std::max(max_z, std::abs(z));
  }
  EXPECT_NEAR(max_r, 1.0, 1e-6);
  EXPECT_NEAR(max_z, 0.5, 1e-6);  // URDF: length is the full extent along z
}

TEST(Mesh, BoxIsTheUnitCube) {
  const Mesh m = make_box();
  EXPECT_EQ(m.vertex_count(), 24u);
  EXPECT_EQ(m.indices.size(), 36u);
  for (float v : m.vertices) EXPECT_LE(std::abs(v), 1.0f);
}

}  // namespace
}  // namespace trackbench::render
