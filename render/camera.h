// Cameras as plain matrices (OpenGL conventions: the eye looks down its -z axis, clip space
// from the projection). World axes follow REP-103: x forward, y left, z up. In the top view
// world x points right and world y points up in the image, as in the XY plots.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "render/settings.h"

namespace trackbench::render {

struct Camera {
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();        // world -> eye
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();  // eye -> clip
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();             // [m] world
  bool orthographic = false;
  double half_height_m = 1.0;  // orthographic only: half the visible world height [m]

  // Straight down onto the ground, `centre` in the middle of the image, world y up the image.
  static Camera top(const Eigen::Vector2d& centre, double half_width_m, double half_height_m);
  // Perspective from `eye` towards `target` with world z up the image (world y when looking
  // straight down). fov_deg is the vertical field of view, aspect = width / height.
  static Camera look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double fov_deg,
                        double aspect);

  Eigen::Matrix4d view_projection() const { return projection * view; }
};

// A top camera that shows every point (plus `margin_m` around them, and 8 % of the extent)
// in an image of the given aspect (width / height). An empty point set shows 2 m around the
// origin.
Camera fit_top_camera(const std::vector<Eigen::Vector2d>& points, double aspect, double margin_m);

// Follows `base` (the robot's base link pose): behind it along its heading and above it,
// looking at a point just ahead of the robot.
Camera chase_camera(const Eigen::Isometry3d& base, double distance_m, double height_m, double fov_deg,
                    double aspect);

// The chase camera's heading, smoothed: a first-order lag of time constant tau_s on the
// robot's heading (the shortest way round), so a robot that turns sharply or wobbles does
// not swing the picture; the position follows exactly, so the robot stays in view. Fed the
// frames in order; deterministic (it depends only on the poses and times it is given).
class ChaseFollower {
 public:
  explicit ChaseFollower(double tau_s) : tau_s_(tau_s) {}
  // The pose to hand to chase_camera() for the base link at `base` at time t_s: base's
  // position, the smoothed heading, level (no pitch or roll).
  Eigen::Isometry3d follow(const Eigen::Isometry3d& base, double t_s);

 private:
  double tau_s_;
  bool started_ = false;
  double heading_ = 0.0, t_s_ = 0.0;  // [rad], [s] of the last frame
};

// Where a world point lands in a width x height image, in pixels from the top-left corner
// (x right, y down; pixel (i, j) covers [i, i+1) x [j, j+1)). Returns false if the point is
// behind the camera or outside the clip volume.
bool project_to_pixel(const Camera& camera, const Eigen::Vector3d& world, int width, int height,
                      Eigen::Vector2d* pixel);

}  // namespace trackbench::render
