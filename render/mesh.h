// Triangle meshes of the URDF primitives, built on the CPU (no GL here) and scaled by the
// shape's size at draw time.
#pragma once

#include <cstdint>
#include <vector>

#include "core/triangle_mesh.h"

namespace trackbench::render {

struct Mesh {
  std::vector<float> vertices;         // interleaved: px py pz nx ny nz
  std::vector<std::uint32_t> indices;  // triangles, counter-clockwise seen from outside
  std::size_t vertex_count() const { return vertices.size() / 6; }
};

Mesh make_box();                         // unit cube centred on the origin: [-0.5, 0.5]^3
Mesh make_cylinder(int segments = 32);   // radius 1, length 1, axis z, centred (as URDF)
Mesh make_sphere(int rings = 16, int segments = 32);  // radius 1
// A file's mesh fitted into the unit cube centred on the origin (its bounds mapped onto
// [-0.5, 0.5]^3; an axis it is flat along is only centred), so that a VisualShape's size scales
// it like a box. Three vertices per triangle with the triangle's normal (CAD meshes have sharp
// edges everywhere; smoothing across them would blur the shape).
Mesh fitted_mesh(const TriangleMesh& mesh);

}  // namespace trackbench::render
