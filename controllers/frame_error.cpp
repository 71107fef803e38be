#include "controllers/frame_error.h"

#include <cmath>

#include "core/kinematics.h"

namespace trackbench {

RobotFrameError robot_frame_error(const Pose2& robot, const Pose2& reference) {
  const double dx = reference.x - robot.x;
  const double dy = reference.y - robot.y;
  const double c = std::cos(robot.theta);
  const double s = std::sin(robot.theta);
  return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(reference.theta - robot.theta)};
}

}  // namespace trackbench
