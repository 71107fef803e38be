// Small value types shared by every part of trackbench. No Bullet, no GL, no sockets here.
// Axes follow REP-103: x forward, y left, z up; SI units; angles in radians.
#pragma once

namespace trackbench {

// Planar pose of the robot's reference point (the axle midpoint) in the world frame.
struct Pose2 {
  double x = 0.0;      // [m]
  double y = 0.0;      // [m]
  double theta = 0.0;  // [rad], heading of the robot's x axis, counter-clockwise from world x
};

// Body twist of a unicycle: forward speed and yaw rate.
struct Twist2 {
  double v = 0.0;      // [m/s]
  double omega = 0.0;  // [rad/s]
};

// Angular speeds of the two wheels about their axles, positive when driving forward.
struct WheelSpeeds {
  double left = 0.0;   // [rad/s]
  double right = 0.0;  // [rad/s]
};

// Per-wheel motor inputs (the paper's U1, U2; a normalised voltage in rad/s).
struct MotorInputs {
  double left = 0.0;
  double right = 0.0;
};

// Torque a wheel's motor applied [N m].
struct WheelTorques {
  double left = 0.0;
  double right = 0.0;
};

// What the kinematics need to know about the robot.
struct DiffDriveGeometry {
  double wheel_radius_m = 0.06;  // r
  double half_track_m = 0.275;   // b: half the distance between the wheel centres
};

// One sample of a reference trajectory: where the reference point is, which way it faces and
// how it moves (the feedforward a tracking controller may use).
struct ReferenceSample {
  double t = 0.0;  // [s]
  Pose2 pose;
  Twist2 twist;
};

}  // namespace trackbench
