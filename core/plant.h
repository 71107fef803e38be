// What the control loop drives: the simulated robot (the motor models and the Bullet world,
// sim/bullet_plant.h) or a real one behind the hardware-in-the-loop bridge (hil/). The loop sees
// only this interface, so one tick reads the same either way.
#pragma once

#include <stdexcept>
#include <vector>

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

// A stretch of a control period over which the motor inputs stay constant.
struct InputPiece {
  double duration_s = 0.0;
  MotorInputs u;
};

class Plant {
 public:
  virtual ~Plant() = default;
  // The measurement at the start of the current tick.
  virtual PlantMeasurement measure() = 0;
  // Runs one control period with motor inputs u (and, for plants that close their own speed
  // loop, the desired wheel speeds behind them).
  virtual PlantReport advance(const MotorInputs& u, const WheelSpeeds& desired) = 0;
  // Runs one control period over which the motor inputs change (control.compute_delay: the
  // command computed late takes effect part-way through the period, the earlier one held until
  // then): pieces[i].u for pieces[i].duration_s, in order, the durations summing to the period.
  // A simulated plant only: on a real robot a computation's delay is real, not modelled, and the
  // default refuses (the scenario loader refuses compute_delay with hardware in the loop first).
  virtual PlantReport advance_pieces(const std::vector<InputPiece>& pieces, const WheelSpeeds& desired) {
    (void)pieces;
    (void)desired;
    throw std::logic_error("this plant cannot change its inputs part-way through a control period");
  }
};

}  // namespace trackbench
