// The lockstep loop. One control tick reads top to bottom:
//   reference -> measurement -> controller -> inverse kinematics -> inner wheel loops ->
//   plant (motor models -> physics substeps) -> record.
// Nothing in the loop reads a global, and the wall clock only times the controller's step
// (TickRecord::step_time_s), which changes the run only with control.compute_delay: measured:
// the same scenario gives the same bits.
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "controllers/controller.h"
#include "core/kinematics.h"
#include "core/plant.h"
#include "core/trajectory.h"
#include "sim/bullet_plant.h"
#include "sim/scenario.h"

namespace trackbench {

// Everything that happened in one control tick, at its start time t (the pose is the one the
// controller saw; commands are those it issued at t and held until t + period).
struct TickRecord {
  std::int64_t k = 0;
  double t = 0.0;  // [s]
  Pose2 pose;            // the true measured pose (before sensor noise)
  bool has_pose = true;  // false for a real robot without odometry (pose columns left blank)
  ReferenceSample reference;
  Twist2 twist_cmd;        // (v, omega) behind the wheel commands
  WheelSpeeds wheels_cmd;  // desired wheel speeds after the clamp [rad/s]
  WheelSpeeds wheels;      // measured wheel speeds [rad/s]
  MotorInputs u;           // motor inputs from the inner loops
  TrackingError error;     // reference - measured pose
  WheelTorques torque;     // wheel motor torque at the end of the tick [N m]
  bool speed_limited = false;   // a desired wheel speed hit control.max_wheel_speed_radps
  bool torque_limited = false;  // a wheel motor ran at its torque limit
  bool link_fault = false;      // hardware in the loop: the watchdog stopped the wheels
  // Wall-clock time of the controller's step [s]: not deterministic, so never in trajectory.csv
  // (metrics.json's step_time_* figures).
  double step_time_s = 0.0;
};

class Simulation {
 public:
  // The simulated robot (BulletPlant) and the scenario's controller, unless a plant or a
  // controller is handed in (the hardware-in-the-loop bridge does both).
  explicit Simulation(const Scenario& scenario, std::unique_ptr<Plant> plant = nullptr,
                      std::unique_ptr<Controller> controller = nullptr);

  // Runs one control tick and returns what happened in it.
  TickRecord tick();
  bool done() const { return k_ >= scenario_.ticks(); }
  std::int64_t ticks_done() const { return k_; }
  double time_s() const { return static_cast<double>(k_) * scenario_.period_s; }

  // The simulated robot, or nullptr when the plant is real.
  const BulletPlant* bullet() const { return bullet_; }
  Plant& plant() { return *plant_; }
  const Trajectory& trajectory() const { return *trajectory_; }
  const Scenario& scenario() const { return scenario_; }

 private:
  const Scenario& scenario_;
  void add_noise(Observation& obs);
  void fill_horizon(Observation& obs) const;
  // control.compute_delay: queues this tick's inputs to take effect delay_s after its start and
  // returns the period's pieces (the inputs in effect, and those that take effect in it).
  std::vector<InputPiece> delayed_inputs(const MotorInputs& u, double delay_s);

  std::unique_ptr<Plant> plant_;
  const BulletPlant* bullet_ = nullptr;
  std::unique_ptr<Trajectory> trajectory_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<WheelSpeedLoop> left_loop_, right_loop_;
  // The inner loops' model of each motor: a copy of the nominal model run open loop on the same
  // inputs (an observer of the unmeasured second state), in simulation as on real hardware.
  MotorModel left_model_, right_model_;
  NoiseSource noise_;  // seeded with the scenario's seed
  // control.compute_delay: the inputs computed but not yet in effect, each with the tick and the
  // offset into it at which it takes effect (in order: a command never overtakes an earlier
  // one), and the inputs in effect at the start of the current tick (zero before the first).
  struct PendingInputs {
    std::int64_t tick;
    double offset_s;
    MotorInputs u;
  };
  std::deque<PendingInputs> pending_;
  std::string reset_failure_;  // the controller's reset() threw: the first tick reports it
  MotorInputs in_effect_;
  std::int64_t k_ = 0;
};

}  // namespace trackbench
