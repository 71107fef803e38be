// What load_urdf (sim/robot_model.h) and load_sdf (sim/sdf_model.h) share once their file is
// parsed into a RobotModel: the mesh files read, fixed joints and massless links lumped as Gazebo
// does, and the mesh collisions of what can be a wheel fitted with a cylinder. One function, so
// that a URDF and its SDF twin become the same model by the same steps.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "sim/robot_model.h"

namespace trackbench {

// A <mesh> of the parsed model whose file is still to be read: its Geometry holds mesh_uri and
// mesh_scale; the rest is for messages.
struct MeshElement {
  int link = -1;           // index into RobotModel::links (before lumping)
  bool visual = false;     // a visual, else a collision
  std::size_t index = 0;   // into that link's visuals or collisions
  std::string where;       // "FILE:LINE" of the element, the start of every message about it
  std::string what;        // "link 'NAME' visual 0": what the element is, after `where`
  std::string scale_text;  // its scale as written, "" when not given
  bool colour_from_file = false;  // a visual with no colour of its own: the file's diffuse colour
  std::string dir;  // the folder a relative URI is relative to: that of the file the element is in
};

// Where a model's mesh URIs lead.
struct MeshSource {
  // The absolute path a URI of an element in a file of folder `dir` stands for; throws
  // ConfigError with the reason alone (put after "WHERE: WHAT: mesh 'URI': ").
  std::function<std::string(const std::string& uri, const std::string& dir)> resolve;
  std::string described_as;  // "URDF", "model": "the URDF's meshes hold more than N triangles"
};

// `model` (links in tree order, joints with their child links) with, in this order:
// 1. each mesh of `meshes` read (sim/mesh_file.h: each file once, kMaxRobotMeshTriangles in all,
//    every scaled vertex finite and within kMaxMeshReachM): "WHERE: WHAT: mesh 'URI': why";
// 2. links on fixed joints and massless links lumped into their parents (sim/urdf_lumping.h);
// 3. the mesh collisions of links that can be wheels (rotary, from the root, about its y axis)
//    replaced by a fitted cylinder (fitted_cylinder).
RobotModel finish_robot_model(RobotModel model, const std::vector<MeshElement>& meshes, const MeshSource& source);

}  // namespace trackbench
