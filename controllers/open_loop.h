// open_loop: a fixed schedule of (v, omega) or wheel speeds, ignoring the measurement.
// Useful to check the physics against the kinematics and to drive the robot by hand.
#pragma once

#include "controllers/controller.h"

namespace trackbench {

struct OpenLoopParams {
  bool wheel_speeds = false;  // schedule values are (left, right) [rad/s] instead of (v, omega)
  // Rows [t_start_s, a, b]: from t_start_s until the next row the command is (a, b).
  NumberMatrix schedule{{0.0, 0.0, 0.0}};
  // Linear transition time between successive values, starting at each row's t_start_s
  // (and from rest at t = 0). 0 gives steps.
  double ramp_s = 0.0;
};

// The command the schedule holds at time t (a, b), for tests and plots.
std::pair<double, double> open_loop_value(const OpenLoopParams& p, double t_s);

ControllerEntry open_loop_entry();

}  // namespace trackbench
