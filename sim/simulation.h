// The lockstep loop. One control tick reads top to bottom:
//   reference -> measurement -> controller -> inverse kinematics -> inner wheel loops ->
//   motor models -> physics substeps -> record.
// Nothing in the loop reads the wall clock or a global: the same scenario gives the same bits.
#pragma once

#include <memory>

#include "controllers/controller.h"
#include "core/kinematics.h"
#include "core/motor_model.h"
#include "core/trajectory.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace trackbench {

// Everything that happened in one control tick, at its start time t (the pose is the one the
// controller saw; commands are those it issued at t and held until t + period).
struct TickRecord {
  std::int64_t k = 0;
  double t = 0.0;  // [s]
  Pose2 pose;
  ReferenceSample reference;
  Twist2 twist_cmd;        // (v, omega) behind the wheel commands
  WheelSpeeds wheels_cmd;  // desired wheel speeds after the clamp [rad/s]
  WheelSpeeds wheels;      // measured wheel speeds [rad/s]
  MotorInputs u;           // motor inputs from the inner loops
  TrackingError error;     // reference - measured pose
  WheelTorques torque;     // joint motor torque in the tick's last physics step [N m]
  bool speed_limited = false;   // a desired wheel speed hit control.max_wheel_speed_radps
  bool torque_limited = false;  // a wheel motor ran at its torque limit
};

class Simulation {
 public:
  explicit Simulation(const Scenario& scenario);

  // Runs one control tick and returns what happened in it.
  TickRecord tick();
  bool done() const { return k_ >= scenario_.ticks(); }
  std::int64_t ticks_done() const { return k_; }
  double time_s() const { return static_cast<double>(k_) * scenario_.period_s; }

  const World& world() const { return *world_; }
  const Trajectory& trajectory() const { return *trajectory_; }
  const Scenario& scenario() const { return scenario_; }
  std::int64_t physics_steps() const { return physics_steps_; }

 private:
  const Scenario& scenario_;
  std::unique_ptr<World> world_;
  std::unique_ptr<Trajectory> trajectory_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<WheelSpeedLoop> left_loop_, right_loop_;
  MotorModel left_motor_, right_motor_;
  std::int64_t k_ = 0;
  std::int64_t physics_steps_ = 0;
};

}  // namespace trackbench
