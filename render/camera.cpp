#include "render/camera.h"

#include <algorithm>
#include <cmath>

namespace trackbench::render {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The classic gluLookAt matrix: rows are the eye's right, up and backward axes.
Eigen::Matrix4d look_at_matrix(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                               const Eigen::Vector3d& up_hint) {
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d up = up_hint;
  // Looking (nearly) along the hint: fall back to world +y so a straight-down view has
  // world x to the right and world y up, like the top camera.
  if (std::abs(f.dot(up.normalized())) > 0.999) up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d perspective(double fov_y_rad, double aspect, double z_near, double z_far) {
  const double f = 1.0 / std::tan(fov_y_rad / 2.0);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = f;
  p(2, 2) = (z_far + z_near) / (z_near - z_far);
  p(2, 3) = 2.0 * z_far * z_near / (z_near - z_far);
  p(3, 2) = -1.0;
  return p;
}

Eigen::Matrix4d ortho(double l, double r, double b, double t, double n, double f) {
  Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
  p(0, 0) = 2.0 / (r - l);
  p(1, 1) = 2.0 / (t - b);
  p(2, 2) = -2.0 / (f - n);
  p(0, 3) = -(r + l) / (r - l);
  p(1, 3) = -(t + b) / (t - b);
  p(2, 3) = -(f + n) / (f - n);
  return p;
}

}  // namespace

Camera Camera::top(const Eigen::Vector2d& centre, double half_width_m, double half_height_m) {
  // 20 m above the ground and 40 m deep: robots are well under a metre tall, and the depth
  // buffer keeps millimetre resolution for the path ribbons lying 1-5 mm above the ground.
  constexpr double kHeight = 20.0;
  Camera c;
  c.eye = {centre.x(), centre.y(), kHeight};
  c.view = look_at_matrix(c.eye, {centre.x(), centre.y(), 0.0}, Eigen::Vector3d::UnitZ());
  c.projection = ortho(-half_width_m, half_width_m, -half_height_m, half_height_m, 1.0, 40.0);
  c.orthographic = true;
  c.half_height_m = half_height_m;
  return c;
}

Camera Camera::look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double fov_deg,
                       double aspect) {
  Camera c;
  c.eye = eye;
  c.view = look_at_matrix(eye, target, Eigen::Vector3d::UnitZ());
  // Near plane 5 cm: the chase camera never comes closer to the robot than that; far 200 m
  // covers any arena with enough depth precision at 24 bits.
  c.projection = perspective(fov_deg * kPi / 180.0, aspect, 0.05, 200.0);
  return c;
}

Camera fit_top_camera(const std::vector<Eigen::Vector2d>& points, double aspect, double margin_m) {
  Eigen::Vector2d lo(-2.0, -2.0), hi(2.0, 2.0);
  if (!points.empty()) {
    lo = hi = points.front();
    for (const auto& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  const Eigen::Vector2d centre = (lo + hi) / 2.0;
  const Eigen::Vector2d extent = hi - lo;
  double hw = extent.x() / 2.0 * 1.08 + margin_m;
  double hh = extent.y() / 2.0 * 1.08 + margin_m;
  hw = std::max(hw, 0.25);
  hh = std::max(hh, 0.25);
  // Grow the short side so the world is not stretched.
  if (hw / hh < aspect) hw = hh * aspect;
  else hh = hw / aspect;
  return Camera::top(centre, hw, hh);
}

Camera chase_camera(const Eigen::Isometry3d& base, double distance_m, double height_m, double fov_deg,
                    double aspect) {
  const Eigen::Vector3d p = base.translation();
  // Heading from the base link's x axis projected on the ground, so a pitching robot does
  // not make the camera bob up and down.
  Eigen::Vector3d forward = base.linear().col(0);
  forward.z() = 0.0;
  if (forward.norm() < 1e-9) forward = Eigen::Vector3d::UnitX();
  forward.normalize();
  const Eigen::Vector3d ground(p.x(), p.y(), 0.0);
  const Eigen::Vector3d eye = ground - distance_m * forward + Eigen::Vector3d(0, 0, height_m);
  const Eigen::Vector3d target = ground + 0.6 * forward + Eigen::Vector3d(0, 0, 0.1);
  return Camera::look_at(eye, target, fov_deg, aspect);
}

Eigen::Isometry3d ChaseFollower::follow(const Eigen::Isometry3d& base, double t_s) {
  const Eigen::Vector3d x = base.linear().col(0);
  const double target = std::atan2(x.y(), x.x());
  if (!started_ || tau_s_ <= 0.0) {
    heading_ = target;
  } else {
    // h += (1 - exp(-dt / tau)) * wrap(target - h): the exact step of dh/dt = (target - h) / tau
    // for a target held over the interval.
    const double dt = std::max(t_s - t_s_, 0.0);
    const double a = 1.0 - std::exp(-dt / tau_s_);
    const double d = std::remainder(target - heading_, 2.0 * kPi);
    heading_ = std::remainder(heading_ + a * d, 2.0 * kPi);
  }
  started_ = true;
  t_s_ = t_s;
  return Eigen::Translation3d(base.translation()) * Eigen::AngleAxisd(heading_, Eigen::Vector3d::UnitZ()) *
         Eigen::Isometry3d::Identity();
}

bool project_to_pixel(const Camera& camera, const Eigen::Vector3d& world, int width, int height,
                      Eigen::Vector2d* pixel) {
  const Eigen::Vector4d clip = camera.view_projection() * world.homogeneous();
  if (clip.w() <= 0.0) return false;
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  if ((ndc.array().abs() > 1.0).any()) return false;
  // NDC y is up, image rows go down.
  *pixel = {(ndc.x() + 1.0) / 2.0 * width, (1.0 - ndc.y()) / 2.0 * height};
  return true;
}

}  // namespace trackbench::render
