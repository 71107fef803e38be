#include "hil/remote_plant.h"

#include <cmath>

#include "core/kinematics.h"

namespace trackbench::hil {

Pose2 rebase_pose(const Pose2& start, const Pose2& origin, const Pose2& pose) {
  // origin^-1 * pose: the displacement since the first reading, in the first reading's frame.
  const double dx = pose.x - origin.x, dy = pose.y - origin.y;
  const double co = std::cos(origin.theta), so = std::sin(origin.theta);
  const double rx = co * dx + so * dy, ry = -so * dx + co * dy;
  // start * (that): the same displacement from the scenario's initial pose.
  const double cs = std::cos(start.theta), ss = std::sin(start.theta);
  return {start.x + cs * rx - ss * ry, start.y + ss * rx + cs * ry,
          wrap_angle(start.theta + (pose.theta - origin.theta))};
}

double counts_to_angle_rad(std::int32_t from, std::int32_t to, std::uint32_t counts_per_rev) {
  const auto delta = static_cast<std::int32_t>(static_cast<std::uint32_t>(to) -
                                               static_cast<std::uint32_t>(from));
  return 2.0 * M_PI * static_cast<double>(delta) / static_cast<double>(counts_per_rev);
}

RemotePlant::RemotePlant(BoardBridge& bridge, const DiffDriveGeometry& geometry, double period_s,
                         const Pose2& start_pose)
    : bridge_(bridge), geometry_(geometry), period_s_(period_s), start_pose_(start_pose) {
  measurement_.pose = start_pose;
  measurement_.has_pose = false;  // until the first reading says otherwise
}

bool RemotePlant::wait_first_reading() {
  // The cap is a backstop only: the bridge's watchdog ends the wait after timeout_s.
  for (int i = 0; i < 100000 && readings_ == 0; ++i) {
    last_ = bridge_.exchange(WheelCommandMessage{});
    if (last_.fresh && last_.encoder) take(*last_.encoder);
    if (bridge_.fault_latched()) return false;
  }
  return readings_ > 0;
}

PlantReport RemotePlant::advance(const MotorInputs& u, const WheelSpeeds& desired) {
  WheelCommandMessage c;
  // The bridge stamps the kind from hil.plant_command; the numbers must match it.
  if (bridge_.config().plant_command == CommandKind::kMotorInputs) {
    c.left = u.left;
    c.right = u.right;
  } else {
    c.left = desired.left;
    c.right = desired.right;
  }
  last_ = bridge_.exchange(c);
  if (last_.fresh && last_.encoder) take(*last_.encoder);
  PlantReport report;
  report.link_fault = last_.safe_stop;
  return report;
}

void RemotePlant::take(const EncoderMessage& e) {
  ++readings_;
  measurement_.wheel_speeds = e.speeds;
  if (e.has_odometry()) {
    if (!odometry_origin_) odometry_origin_ = e.odometry;
    measurement_.pose = rebase_pose(start_pose_, *odometry_origin_, e.odometry);
    measurement_.has_pose = true;
  } else {
    // Dead reckoning for the controller only (has_pose stays false). Counts are exact over lost
    // readings; without them, the speeds held over one control period.
    WheelSpeeds travelled{e.speeds.left * period_s_, e.speeds.right * period_s_};  // [rad]
    if (e.counts_per_rev > 0 && previous_ && previous_->counts_per_rev == e.counts_per_rev) {
      travelled = {counts_to_angle_rad(previous_->left_counts, e.left_counts, e.counts_per_rev),
                   counts_to_angle_rad(previous_->right_counts, e.right_counts, e.counts_per_rev)};
    } else if (!previous_) {
      travelled = {0.0, 0.0};  // the first reading is where the robot was put down
    }
    // Wheel angles over "one unit of time" are the arc's (v, omega) times that unit.
    measurement_.pose =
        integrate_unicycle(measurement_.pose, forward_kinematics(geometry_, travelled), 1.0);
    measurement_.has_pose = false;
  }
  previous_ = e;
}

}  // namespace trackbench::hil
