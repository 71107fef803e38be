// A kinematic closed loop for controller tests, with no physics world: the unicycle (core
// integrate_unicycle) driven by the paper's motor model on each wheel through an inner wheel loop,
// at the control period. The same tick order as the simulator: reference -> measurement ->
// controller -> inverse kinematics -> wheel loops -> motor models -> kinematics.
#pragma once

#include <memory>
#include <string>

#include "controllers/controller.h"
#include "core/motor_model.h"
#include "core/trajectory.h"

namespace trackbench::testing {

// The paper's identified motor (section V) with C = [1 0]: state 1 is the wheel speed
// (paper-notes: the printed C = [0 1] has zero DC gain).
MotorModelParams paper_motor();

struct KinematicSimConfig {
  double duration_s = 200.0;
  double dt_s = 0.01;
  Pose2 start;
  std::string wheel_loop = "none";  // a wheel_loop_registry() name, created with its defaults
  MotorModelParams motor = paper_motor();
  DiffDriveGeometry geometry;
};

// Metrics of the world-frame position error reference - actual, sampled at every tick (the
// names follow metrics.json of issue 3).
struct KinematicRun {
  double max_error_norm_m = 0.0;  // max over time of |e|
  double max_abs_ex_m = 0.0;
  double max_abs_ey_m = 0.0;
  double axis_max_norm_m = 0.0;   // sqrt(max|ex|^2 + max|ey|^2), the Table I reading
  double final_error_m = 0.0;     // |e| at the end
  double max_error_after_half_m = 0.0;  // max |e| over the second half of the run
  Pose2 final_pose;
  bool finite = true;
};

KinematicRun run_kinematic(Controller& controller, const Trajectory& trajectory, const KinematicSimConfig& cfg);

// Creates a controller by registry name with its default parameters (and the entry's check).
std::unique_ptr<Controller> make_default_controller(const std::string& name, double period_s = 0.01);

}  // namespace trackbench::testing
