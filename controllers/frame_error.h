// The tracking error seen from the robot, shared by the tracking laws (Kanayama et al. 1990).
#pragma once

#include "core/types.h"

namespace trackbench {

// Reference pose minus robot pose, rotated into the robot frame:
//     e_x =  cos(th) (x_r - x) + sin(th) (y_r - y)   [m]   ahead of the robot
//     e_y = -sin(th) (x_r - x) + cos(th) (y_r - y)   [m]   to the robot's left
//     e_theta = wrap(th_r - th)                      [rad]
struct RobotFrameError {
  double ex = 0.0;
  double ey = 0.0;
  double etheta = 0.0;
};
RobotFrameError robot_frame_error(const Pose2& robot, const Pose2& reference);

}  // namespace trackbench
