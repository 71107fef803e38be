// Reading the triangle meshes a URDF's <mesh filename> names: STL (ASCII and binary), OBJ and
// COLLADA (.dae), through assimp, which no other file of trackbench includes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "core/triangle_mesh.h"

namespace trackbench {

// Limits (docs/outputs.md, Limits): a binary STL of 500 000 triangles is 25 MB; published robot
// descriptions ship meshes of a few thousand to a few 100 000 triangles.
inline constexpr std::uintmax_t kMaxMeshFileBytes = 32 * 1024 * 1024;
inline constexpr std::size_t kMaxMeshTriangles = 500000;        // in one file
inline constexpr std::size_t kMaxRobotMeshTriangles = 2000000;  // in all the files of one URDF
// A mesh's vertices after every scale (the file's transforms and unit, then the URDF's <mesh
// scale>) lie within this many metres of its origin along each axis (load_urdf checks it): a
// robot part is metres at most, and a collision mesh scaled by 1e20 ran to "completed" with the
// robot turned over, silently.
inline constexpr double kMaxMeshReachM = 1000.0;

// The file's triangles in its own frame, in metres: every node's transform applied, a COLLADA
// <unit meter> applied, a COLLADA <up_axis> ignored (as RViz does: the file's coordinates are
// the link's, docs/physics.md). Throws ConfigError with the reason alone ("PATH: no such file",
// "PATH: cannot be read (...)", "PATH: ... larger than ...", "PATH: is a FIFO, not a regular
// file", "names OTHER, which is a FIFO, ..." for a file assimp would open for it (an OBJ's
// mtllib), "line N: ..." from the COLLADA pre-scan (sim/collada_guard.h), "not a mesh assimp can
// read: ...", "has no triangles", "more than N triangles", "mesh format '.ply' is not supported
// ..."), for the URDF loader to put after the element it came from. The file and every file
// assimp opens for it must be regular files; a .dae passes check_collada_text before assimp
// reads it.
std::shared_ptr<const TriangleMesh> load_mesh_file(const std::string& path);

}  // namespace trackbench
