// The floor the robot drives on (`ground:`): a plane through the world origin, tilted by
// slope_rad with its steepest ascent along uphill_heading_rad, and static boxes resting on it.
// Plain values and the geometry that the physics (sim/world.cpp), the load-time checks and the
// frames (sim/run_render.cpp) share; no Bullet here. Axes are REP-103: z up, gravity along -z.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <utility>
#include <vector>

#include "core/types.h"
#include "sim/robot_model.h"

namespace trackbench {

struct GroundBox {
  Eigen::Vector3d size_m = Eigen::Vector3d::Constant(0.1);  // full extents along its own x, y, z
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();     // world (x, y) of its bottom face's centre
  double yaw_rad = 0.0;    // its x axis seen from above, counter-clockwise from world x
  double friction = -1.0;  // Coulomb friction; < 0: the ground's (physics.ground_friction)
};

struct Ground {
  double slope_rad = 0.0;           // angle of the plane to the horizontal
  double uphill_heading_rad = 0.0;  // direction of steepest ascent in the world xy plane
  std::vector<GroundBox> boxes;

  bool level() const { return slope_rad == 0.0; }
  bool flat() const { return level() && boxes.empty(); }  // the z = 0 floor of old
  // Unit normal of the plane, pointing up.
  Eigen::Vector3d normal() const;
  // z of the plane above (or below) world (x, y): tan(slope) * (x cos(heading) + y sin(heading)).
  double height_at(double x, double y) const;
  // A frame on the plane's surface above (x, y): z along the normal, x the direction in the plane
  // whose projection on the world xy plane has heading `yaw` (so a planar pose (x, y, yaw) reads
  // back unchanged). On the level ground exactly Rz(yaw) at z = 0.
  Eigen::Isometry3d surface_frame(double x, double y, double yaw) const;
  // World pose of a box's centre: resting on the plane, tilted with it.
  Eigen::Isometry3d box_pose(const GroundBox& box) const;
  // The outline of a box seen from above (the convex hull of its corners projected on xy),
  // counter-clockwise.
  std::vector<Eigen::Vector2d> box_footprint(const GroundBox& box) const;
};

// How far the chassis left the ground surface over a run (metrics.json's chassis_* figures when
// the ground has a slope or boxes): the root frame's height above the plane (along its normal)
// over that at t = 0, and its pitch and roll to the plane, from root poses sampled every tick.
class ChassisExcursion {
 public:
  ChassisExcursion(const Ground& ground, const Eigen::Isometry3d& root_at_start);
  void add(const Eigen::Isometry3d& root);
  // chassis_rise_max_m, chassis_rise_min_m, chassis_pitch_max_rad (|pitch|, nose up or down),
  // chassis_roll_max_rad (|roll|).
  std::vector<std::pair<std::string, double>> metrics() const;

 private:
  Eigen::Vector3d normal_;
  double start_height_m_;
  double rise_max_m_ = 0.0, rise_min_m_ = 0.0, pitch_max_rad_ = 0.0, roll_max_rad_ = 0.0;
};

// The rectangle the robot covers seen from above, in its root frame: the bounding box of every
// collision element (the wheel spheres when `wheel_spheres`) at zero joint angles, so that a box
// placed inside it at initial_pose is refused at load.
Eigen::AlignedBox2d robot_footprint(const RobotModel& robot, const WheelJoints& wheels, bool wheel_spheres);

// Whether two convex polygons (counter-clockwise) overlap, touching excluded (separating axes).
bool convex_polygons_overlap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b);

}  // namespace trackbench
