// The controller interfaces. A controller sees an Observation (value types only, never Bullet)
// and returns a Command; it is created by name from a registry with validated parameters, and
// can be unit-tested without a world.
//
// Two layers, as in the paper's Figure 4:
//   * a (tracking) Controller: observation -> body twist (v, omega) or wheel speeds;
//   * a WheelSpeedLoop per wheel: desired and measured wheel speed -> motor input u.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/motor_model.h"
#include "core/params.h"
#include "core/types.h"

namespace trackbench {

struct Observation {
  double t = 0.0;             // [s] time of this control tick
  Pose2 pose;                 // measured pose of the axle midpoint
  WheelSpeeds wheel_speeds;   // measured wheel speeds [rad/s]
  ReferenceSample reference;  // the reference at t
  // The reference at t + preview_horizon_s() (equal to `reference` when the controller asks
  // for no preview). A controller never sees further ahead than it asked for.
  ReferenceSample preview;
};

struct Command {
  enum class Kind { kTwist, kWheelSpeeds };
  Kind kind = Kind::kTwist;
  Twist2 twist;        // used when kind == kTwist; inverse kinematics turn it into wheel speeds
  WheelSpeeds wheels;  // used when kind == kWheelSpeeds [rad/s]

  static Command from_twist(Twist2 t) { return Command{Kind::kTwist, t, {}}; }
  static Command from_wheels(WheelSpeeds w) { return Command{Kind::kWheelSpeeds, {}, w}; }
};

// What every controller may rely on, fixed for a run.
struct ControllerSetup {
  DiffDriveGeometry geometry;
  double period_s = 0.01;  // control period
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Called once before the first step, and again whenever a run restarts.
  virtual void reset(const Observation& first) { (void)first; }
  virtual Command step(const Observation& obs) = 0;
  // How far ahead of t the controller wants to see the reference [s].
  virtual double preview_horizon_s() const { return 0.0; }
};

struct ControllerEntry {
  std::string name;
  std::string summary;
  std::vector<ParamSpec> params;
  ParamSetCheck check;  // cross-key rules; may be empty
  std::function<std::unique_ptr<Controller>(const ParamSet&, const ControllerSetup&)> create;
};

// ---- inner wheel-speed loop --------------------------------------------------------------------

struct WheelLoopSetup {
  MotorModelParams motor;  // the wheel's motor model, for model-based designs
  double period_s = 0.01;
};

struct WheelLoopInput {
  double desired_radps = 0.0;   // from inverse kinematics
  double measured_radps = 0.0;  // read back from the physics joint
  // The motor model's state before this tick's input (an observer's estimate on real hardware;
  // exact in simulation). state(0) is the wheel speed (see models/motor_paper.yaml).
  Eigen::VectorXd motor_state;
};

class WheelSpeedLoop {
 public:
  virtual ~WheelSpeedLoop() = default;
  virtual void reset() {}
  // Returns the motor input u for this tick.
  virtual double step(const WheelLoopInput& in) = 0;
};

struct WheelLoopEntry {
  std::string name;
  std::string summary;
  std::vector<ParamSpec> params;
  ParamSetCheck check;  // may be empty
  std::function<std::unique_ptr<WheelSpeedLoop>(const ParamSet&, const WheelLoopSetup&)> create;
};

// Registries (controllers/registry.cpp lists every entry explicitly: no static-init tricks).
const std::vector<ControllerEntry>& controller_registry();
const ControllerEntry* find_controller(const std::string& name);
const std::vector<WheelLoopEntry>& wheel_loop_registry();
const WheelLoopEntry* find_wheel_loop(const std::string& name);

}  // namespace trackbench
