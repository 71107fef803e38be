// Differential-drive kinematics, paper eqs 14-17, and angle helpers.
#pragma once

#include "core/types.h"

namespace trackbench {

// Eqs 14, 15: v = r (wr + wl) / 2, omega = r (wr - wl) / (2 b).
Twist2 forward_kinematics(const DiffDriveGeometry& geometry, const WheelSpeeds& wheels);

// Eqs 16, 17: wr = (v + b omega) / r, wl = (v - b omega) / r.
WheelSpeeds inverse_kinematics(const DiffDriveGeometry& geometry, const Twist2& twist);

// Wraps an angle to (-pi, pi].
double wrap_angle(double angle_rad);

// Exact integration of the unicycle x' = v cos(theta), y' = v sin(theta), theta' = omega over dt
// with v and omega held constant (an arc, or a straight segment when omega is ~0).
Pose2 integrate_unicycle(const Pose2& pose, const Twist2& twist, double dt_s);

// Position error of `actual` against `reference`, in the world frame and in the reference frame.
struct TrackingError {
  double ex = 0.0;      // [m] world x: reference - actual
  double ey = 0.0;      // [m] world y: reference - actual
  double norm = 0.0;    // [m]
  double heading = 0.0; // [rad] wrapped reference heading - actual heading
};
TrackingError tracking_error(const Pose2& reference, const Pose2& actual);

}  // namespace trackbench
