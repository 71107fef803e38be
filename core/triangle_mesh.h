// A triangle mesh as plain values: what a URDF <mesh> file holds once read (sim/mesh_file.h),
// shared immutable between the robot model, the Bullet world and the renderer.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace trackbench {

struct TriangleMesh {
  // [m] in the mesh file's own frame, after the file's unit (COLLADA <unit>) and before the
  // URDF's <mesh scale>.
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // indices into vertices
  // The file's own diffuse colour (the material of most of its triangles), if it names one.
  std::optional<Eigen::Vector4f> diffuse_rgba;

  // The axis-aligned bounds of the vertices scaled by `scale` (empty for no vertices).
  Eigen::AlignedBox3d bounds(const Eigen::Vector3d& scale = Eigen::Vector3d::Ones()) const {
    Eigen::AlignedBox3d box;
    for (const auto& v : vertices) box.extend(Eigen::Vector3d(v.cast<double>().cwiseProduct(scale)));
    return box;
  }
};

}  // namespace trackbench
