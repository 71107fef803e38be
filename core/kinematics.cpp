#include "core/kinematics.h"

#include <cmath>

namespace trackbench {

Twist2 forward_kinematics(const DiffDriveGeometry& geometry, const WheelSpeeds& wheels) {
  const double r = geometry.wheel_radius_m;
  const double b = geometry.half_track_m;
  return {r * (wheels.right + wheels.left) / 2.0, r * (wheels.right - wheels.left) / (2.0 * b)};
}

WheelSpeeds inverse_kinematics(const DiffDriveGeometry& geometry, const Twist2& twist) {
  const double r = geometry.wheel_radius_m;
  const double b = geometry.half_track_m;
  return {(twist.v - b * twist.omega) / r, (twist.v + b * twist.omega) / r};
}

double wrap_angle(double angle_rad) {
  // remainder() maps to [-pi, pi]; fold -pi onto +pi so the range is (-pi, pi].
  double wrapped = std::remainder(angle_rad, 2.0 * M_PI);
  if (wrapped <= -M_PI) wrapped += 2.0 * M_PI;
  return wrapped;
}

Pose2 integrate_unicycle(const Pose2& pose, const Twist2& twist, double dt_s) {
  const double dtheta = twist.omega * dt_s;
  Pose2 next;
  if (std::abs(dtheta) < 1e-9) {
    // Second-order expansion of the arc: avoids 0/0 and is exact to round-off for tiny turns.
    const double mid = pose.theta + 0.5 * dtheta;
    next.x = pose.x + twist.v * dt_s * std::cos(mid);
    next.y = pose.y + twist.v * dt_s * std::sin(mid);
  } else {
    const double radius = twist.v / twist.omega;
    next.x = pose.x + radius * (std::sin(pose.theta + dtheta) - std::sin(pose.theta));
    next.y = pose.y - radius * (std::cos(pose.theta + dtheta) - std::cos(pose.theta));
  }
  next.theta = wrap_angle(pose.theta + dtheta);
  return next;
}

TrackingError tracking_error(const Pose2& reference, const Pose2& actual) {
  TrackingError e;
  e.ex = reference.x - actual.x;
  e.ey = reference.y - actual.y;
  e.norm = std::hypot(e.ex, e.ey);
  e.heading = wrap_angle(reference.theta - actual.theta);
  return e;
}

}  // namespace trackbench
