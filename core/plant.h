// What the control loop drives: the simulated robot (the motor models and the Bullet world,
// sim/bullet_plant.h) or a real one behind the hardware-in-the-loop bridge (hil/). The loop sees
// only this interface, so one tick reads the same either way.
#pragma once

#include "core/types.h"

namespace trackbench {

struct PlantMeasurement {
  Pose2 pose;                // pose of the axle midpoint
  bool has_pose = true;      // false when a real robot reports no odometry
  WheelSpeeds wheel_speeds;  // measured [rad/s]
  // The pose the controller is given when it is not the truth: dead-reckoned from the wheel
  // encoders (plant.odometry, sim/plant_effects.h). The log keeps `pose`, the truth.
  bool has_odometry = false;
  Pose2 odometry;
};

// What happened while the plant ran one control period.
struct PlantReport {
  WheelTorques torque;          // at the end of the period [N m] (0 when unknown)
  bool torque_limited = false;  // a wheel motor ran at its torque limit
  bool link_fault = false;      // hardware only: the watchdog stopped the wheels
};

class Plant {
 public:
  virtual ~Plant() = default;
  // The measurement at the start of the current tick.
  virtual PlantMeasurement measure() = 0;
  // Runs one control period with motor inputs u (and, for plants that close their own speed
  // loop, the desired wheel speeds behind them).
  virtual PlantReport advance(const MotorInputs& u, const WheelSpeeds& desired) = 0;
};

}  // namespace trackbench
