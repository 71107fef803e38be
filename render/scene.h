// What the renderer draws, as plain values: the robot's visual shapes (from the URDF) posed in
// the world, and poly-lines for the reference and the driven path. The simulation fills these;
// the renderer never sees Bullet and the rest of the code never sees GL.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "core/triangle_mesh.h"

namespace trackbench::render {

struct VisualShape {
  enum class Kind { kBox, kCylinder, kSphere, kMesh };
  Kind kind = Kind::kBox;
  // kBox: full extents (x, y, z); kCylinder: (radius, radius, length), axis along local z as in
  // URDF; kSphere: (radius, radius, radius); kMesh: like kBox, the full extents of the mesh's
  // scaled bounds (negative where the URDF scale mirrors; an axis the mesh is flat along counts
  // as 1 m before the scale), the mesh drawn fitted into that box (render/mesh.h, fitted_mesh).
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  // In its link's frame; kMesh: the centre of the mesh's bounds.
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  // kMesh: the triangles (uploaded once per Renderer, shared by every shape that draws them).
  std::shared_ptr<const TriangleMesh> mesh;
  Eigen::Vector4f rgba{0.7f, 0.7f, 0.7f, 1.0f};
  int link = 0;  // index into SceneFrame::link_poses
};

// The robot's appearance, fixed for a run.
struct RobotVisual {
  std::vector<std::string> link_names;
  std::vector<VisualShape> shapes;
};

// The floor, fixed for a run (the scenario's ground:): the plane z = gradient . (x, y) through
// the world origin, and boxes resting on it. The default is the level floor with nothing on it.
struct GroundVisual {
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  // dz/dx, dz/dy of the plane
  struct Box {
    Eigen::Vector3d size = Eigen::Vector3d::Ones();          // full extents [m]
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // of its centre, in the world
    std::vector<Eigen::Vector2d> footprint;                  // outline seen from above, counter-clockwise
  };
  std::vector<Box> boxes;
};

// One frame: where each link is, and the paths so far. z of path points is ignored (drawn on
// the ground's plane).
struct SceneFrame {
  double t_s = 0.0;
  std::vector<Eigen::Isometry3d> link_poses;  // world pose of each link of RobotVisual
  std::vector<Eigen::Vector2d> reference_path;
  std::vector<Eigen::Vector2d> driven_path;
  // [s] when the robot was at each driven_path point (same size, or empty): the frames fade
  // the older part of the path (DrawOptions::path_fade_s).
  std::vector<double> driven_t_s;
  // The floor: the ground layers (grid, paths, markers) lie on its plane, and its boxes are drawn
  // as boxes in perspective views and as footprints in top views.
  GroundVisual ground;
};

}  // namespace trackbench::render
