// The controller interfaces. A controller sees an Observation (value types only, never Bullet)
// and returns a Command; it is created by name from a registry with validated parameters, and
// can be unit-tested without a world.
//
// Two layers, as in the paper's Figure 4:
//   * a (tracking) Controller: observation -> body twist (v, omega) or wheel speeds;
//   * a WheelSpeedLoop per wheel: desired and measured wheel speed -> motor input u.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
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
  // The reference at t + (i + 1) * period for i = 0 .. preview_samples() - 1: the horizon a
  // predictive controller plans over (empty when the controller asks for none). Where the
  // reference is not known ahead (a controller on the board sees the reference at t only) it is
  // shorter than asked; complete_horizon (controllers/horizon.h) extends it.
  std::vector<ReferenceSample> horizon;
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
  // The wheel-speed clamp the loop applies after the controller (control.max_wheel_speed_radps),
  // for controllers that plan within it [rad/s].
  double max_wheel_speed_radps = std::numeric_limits<double>::infinity();
  // The run's seed (scenario `seed`), for controllers that draw random numbers (mppi): the same
  // scenario and seed give the same run.
  std::uint64_t seed = 1;
  // How long a plugin's or Python controller's reset or step may take before the run ends with
  // status controller_timeout (control.step_timeout_s, plugins/guard.h) [s]. The built-ins are not
  // timed.
  double step_timeout_s = 10.0;
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Called once before the first step, and again whenever a run restarts.
  virtual void reset(const Observation& first) { (void)first; }
  virtual Command step(const Observation& obs) = 0;
  // How far ahead of t the controller wants to see the reference [s].
  virtual double preview_horizon_s() const { return 0.0; }
  // How many samples of the reference ahead (one per control period) the controller wants in
  // Observation::horizon.
  virtual int preview_samples() const { return 0; }
};

struct ControllerEntry {
  std::string name;
  std::string summary;
  std::vector<ParamSpec> params;
  ParamSetCheck check;  // cross-key rules; may be empty
  std::function<std::unique_ptr<Controller>(const ParamSet&, const ControllerSetup&)> create;
  // Where an entry added at run time comes from (a plugin or a Python file, for messages and for
  // the scenarios that may name it); empty for the built-ins.
  std::string origin;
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
  std::string origin;  // as ControllerEntry::origin
};

// Registries. The built-ins are listed explicitly in controllers/registry.cpp (no static-init
// tricks); controllers/registry.cpp also keeps the entries added at run time.
const std::vector<ControllerEntry>& controller_registry();  // the built-ins
const std::vector<WheelLoopEntry>& wheel_loop_registry();
// A built-in or an added entry; nullptr when there is none of that name.
const ControllerEntry* find_controller(const std::string& name);
const WheelLoopEntry* find_wheel_loop(const std::string& name);

// Entries added at run time (C++ plugins, Python controllers). A name already taken is refused
// with std::invalid_argument saying by whom. Entries are never removed, so the pointers the
// find_* functions return stay valid for the life of the process. Safe to call from any thread.
void add_controller(ControllerEntry entry);
void add_wheel_loop(WheelLoopEntry entry);
// The names a scenario may give: the built-ins, then the added entries in the order added.
std::vector<std::string> controller_names();
std::vector<std::string> wheel_loop_names();

// A controller failed during a run (a Python exception, a wrong return type, a non-finite
// command). The run stops at that tick with status "controller_error" and this message.
class ControllerFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace trackbench
