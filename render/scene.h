// What the renderer draws, as plain values: the robot's visual shapes (from the URDF) posed in
// the world, and poly-lines for the reference and the driven path. The simulation fills these;
// the renderer never sees Bullet and the rest of the code never sees GL.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace trackbench::render {

struct VisualShape {
  enum class Kind { kBox, kCylinder, kSphere };
  Kind kind = Kind::kBox;
  // kBox: full extents (x, y, z); kCylinder: (radius, radius, length), axis along local z as in
  // URDF; kSphere: (radius, radius, radius).
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // in its link's frame
  Eigen::Vector4f rgba{0.7f, 0.7f, 0.7f, 1.0f};
  int link = 0;  // index into SceneFrame::link_poses
};

// The robot's appearance, fixed for a run.
struct RobotVisual {
  std::vector<std::string> link_names;
  std::vector<VisualShape> shapes;
};

// One frame: where each link is, and the paths so far. z of path points is ignored (drawn
// slightly above the ground).
struct SceneFrame {
  double t_s = 0.0;
  std::vector<Eigen::Isometry3d> link_poses;  // world pose of each link of RobotVisual
  std::vector<Eigen::Vector2d> reference_path;
  std::vector<Eigen::Vector2d> driven_path;
  // [s] when the robot was at each driven_path point (same size, or empty): the frames fade
  // the older part of the path (DrawOptions::path_fade_s).
  std::vector<double> driven_t_s;
};

}  // namespace trackbench::render
