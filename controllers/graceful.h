// graceful: the smooth control law of J. J. Park and B. Kuipers, "A Smooth Control Law for Graceful
// Motion of Differential Wheeled Mobile Robots in 2D Environment", ICRA 2011, as Nav2's
// nav2_graceful_controller applies it (parameter names and the speed rule are Nav2's; docs/controllers.md
// lists Nav2's defaults beside ours).
//
// Egocentric polar coordinates of a target pose T seen from the robot R, with b the bearing of T
// from R (the line of sight) - the convention of Nav2's EgocentricPolarCoordinates:
//     r = |T - R|,   phi = wrap(theta_T - b),   delta = wrap(theta_R - b).
// With the target fixed and the robot driving at v, omega (derived in docs/controllers.md):
//     r' = -v cos(delta),   phi' = (v / r) sin(delta),   delta' = omega + (v / r) sin(delta).
// The law steers delta onto the "virtual control" delta* = atan(-k_phi phi) so that
//     z = delta - delta*   obeys   z' = -k_delta (v / r) z,
// which gives the curvature kappa = omega / v (the paper's eq. 13, Nav2's calculateCurvature):
//     kappa = -(1 / r) [ k_delta (delta - atan(-k_phi phi)) + (1 + k_phi / (1 + (k_phi phi)^2)) sin(delta) ].
// On z = 0 the slow subsystem phi' = -(v / r) sin(atan(k_phi phi)) takes phi to 0 and r' < 0, so
// V = (r^2 + phi^2) / 2 decreases; for any v > 0 (the speed only rescales time) |z| decreases
// monotonically. The speed (Nav2):
//     v = min( v_linear_max / (1 + beta |kappa|^lambda),  v_linear_max r / slowdown_radius ),
//     clamped to [v_linear_min, v_linear_max];  omega = kappa v, and when |omega| > v_angular_max,
//     omega = +-v_angular_max and v = omega / kappa (the curvature, hence z' above, is kept).
//
// On a timed reference (Nav2 takes the farthest reachable path pose within max_lookahead): the target
// is the reference pose lookahead_time ahead of t (Observation::preview). The slow-down near the
// target then acts as an along-track law: on a straight reference at speed v_r the robot settles
// where v = v_linear_max r / slowdown_radius = v_r, i.e. r = slowdown_radius v_r / v_linear_max behind
// the target; with slowdown_radius = v_linear_max lookahead_time (our defaults: 1.5 = 0.5 * 3) that is
// exactly v_r lookahead_time, so the robot is level with the reference at t. v_linear_min must then
// be 0 (ours; Nav2: 0.1), or a reference slower than v_linear_min is overrun. Near r = 0 (the
// reference stopped under the robot) the command is 0: the polar angles are undefined there.
// Not carried over: the initial and final rotations in place, backward motion, collision checks.
// Wheel limit: with a finite ControllerSetup::max_wheel_speed_radps, v is lowered (omega with it,
// kappa kept) so that |v| + b |omega| <= r max_wheel_speed_radps.
#pragma once

#include "controllers/controller.h"

namespace trackbench {

struct EgoPolar {
  double r = 0.0;      // [m]
  double phi = 0.0;    // [rad] target heading relative to the line of sight
  double delta = 0.0;  // [rad] robot heading relative to the line of sight
};
EgoPolar ego_polar(const Pose2& robot, const Pose2& target);

struct GracefulParams {
  double k_phi = 2.0;
  double k_delta = 1.0;
  double beta = 0.4;
  double lambda = 2.0;
  double v_linear_min = 0.0;    // [m/s]
  double v_linear_max = 0.5;    // [m/s]
  double v_angular_max = 1.0;   // [rad/s]
  double slowdown_radius = 1.5; // [m]
  double lookahead_time = 3.0;  // [s] (ours: the target on a timed reference)
};

// The curvature law above [1/m]; r > 0.
double graceful_curvature(const EgoPolar& e, double k_phi, double k_delta);

// The speed rule above, then the wheel limit of `setup` (kappa kept).
Twist2 graceful_twist(const EgoPolar& e, const GracefulParams& p, const ControllerSetup& setup);

class GracefulController final : public Controller {
 public:
  GracefulController(const GracefulParams& p, const ControllerSetup& setup) : p_(p), setup_(setup) {}
  Command step(const Observation& obs) override;
  double preview_horizon_s() const override { return p_.lookahead_time; }

 private:
  GracefulParams p_;
  ControllerSetup setup_;
};

ControllerEntry graceful_entry();

}  // namespace trackbench
