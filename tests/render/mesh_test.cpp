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

TEST(Mesh, AFileMeshIsFittedIntoTheUnitCubeWithItsTrianglesFacingAsWritten) {
  // A tetrahedron from (1, 2, 3) to (3, 6, 4): its bounds, extents (2, 4, 1) and centre (2, 4, 3.5),
  // become [-0.5, 0.5]^3, so that a shape's size (the scaled extents) draws it to scale.
  TriangleMesh file;
  file.vertices = {{1, 2, 3}, {3, 2, 3}, {1, 6, 3}, {1, 2, 4}};
  file.triangles = {{{0, 2, 1}}, {{0, 1, 3}}, {{0, 3, 2}}, {{1, 2, 3}}};  // counter-clockwise from outside
  const Mesh m = fitted_mesh(file);
  ASSERT_EQ(m.vertex_count(), 12u);  // three per triangle, each with its face's normal
  Eigen::AlignedBox3d box;
  for (std::size_t i = 0; i < m.vertex_count(); ++i)
    box.extend(Eigen::Vector3d(m.vertices[6 * i], m.vertices[6 * i + 1], m.vertices[6 * i + 2]));
  EXPECT_TRUE(box.min().isApprox(Eigen::Vector3d::Constant(-0.5), 1e-6));
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3d::Constant(0.5), 1e-6));
  // Outward from the tetrahedron's own centroid, (-0.25, -0.25, -0.25) once fitted.
  const Eigen::Vector3d centroid = Eigen::Vector3d::Constant(-0.25);
  for (std::size_t v = 0; v < m.vertex_count(); v += 3) {
    const Eigen::Vector3d p(m.vertices[6 * v], m.vertices[6 * v + 1], m.vertices[6 * v + 2]);
    const Eigen::Vector3d n(m.vertices[6 * v + 3], m.vertices[6 * v + 4], m.vertices[6 * v + 5]);
    EXPECT_GT(n.dot(p - centroid), 0.0) << "triangle " << v / 3;
  }
  // The bottom face (z = 3) faces -z.
  EXPECT_NEAR(m.vertices[5], -1.0f, 1e-6f);
}

}  // namespace
}  // namespace trackbench::render
