// The pieces the predictive tracking controllers share (mpc_ltv, nmpc; docs/controllers.md): the
// tracking error in the reference frame, its linearisation about the reference discretised at the
// control period, the map between the twist and the wheel speeds, and the condensed QP of one
// horizon with its wheel-speed and wheel-acceleration limits.
//
// Error (reference frame): with the robot at p = (x, y), theta and the reference at p_r, theta_r,
//     e = [R(theta_r)' (p - p_r); wrap(theta - theta_r)],   R(a) the rotation by a,
// so e_x > 0 is ahead of the reference and e_y > 0 to its left. With the input deviation from the
// reference's feedforward, du = (v - v_r, omega - omega_r), the unicycle gives exactly
//     e_x' = omega_r e_y + v cos(e_theta) - v_r,  e_y' = -omega_r e_x + v sin(e_theta),  e_theta' = du_2,
// and about e = 0, du = 0:
//     e' = [0 w_r 0; -w_r 0 v_r; 0 0 0] e + [1 0; 0 0; 0 1] du
// (the matrices of lqr_design.h's tracking_error_model, which uses the robot frame and the opposite
// signs of e and u: the same linear system). error_model_step gives its zero-order hold over dt in
// closed form.
//
// Decision variables are the wheel speeds' deviations w_k (left, right) [rad/s] from a point w_bar_k
// (the reference's own wheel speeds for mpc_ltv, the linearisation point for nmpc), so the speed
// limit is a bound and the acceleration limit a difference of neighbours.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <vector>

#include "controllers/controller.h"
#include "core/params.h"
#include "core/types.h"
#include "solvers/dense_qp.h"

namespace trackbench::mpc {

using Matrix32 = Eigen::Matrix<double, 3, 2>;

// Cost: sum_{k=1}^{N-1} e_k' Q e_k + e_N' Qf e_N + sum_{k=0}^{N-1} du_k' R du_k, Q = diag(q),
// R = diag(r) on du = (v - v_r, omega - omega_r). Qf (terminal_weight): the DARE's solution of the
// last stage's model (the cost to go of the infinite-horizon LQR: the unconstrained MPC is that LQR
// on a reference of constant twist, whatever N), or qf_scale Q.
struct Weights {
  Eigen::Vector3d q{10.0, 10.0, 1.0};
  Eigen::Vector2d r{1.0, 1.0};
  bool terminal_dare = true;
  double qf_scale = 10.0;
  // The DARE of the linearisation has no solution at v_r = 0 (e_y unreachable): it is solved at
  // sign(v_r) max(|v_r|, this), as lqr_tracking does.
  double min_design_speed_mps = 0.01;
};

// The references r_0 (at t) .. r_N (at t + N dt): obs.reference, then complete_horizon's N samples.
std::vector<ReferenceSample> horizon_references(const Observation& obs, int n, double dt);
// The feedforward of stage k (t + k dt .. t + (k + 1) dt): the mean of r_k's and r_{k+1}'s twists
// (the midpoint rule: a varying twist held at its start value would bias the input by
// omega_r' dt / 2, which the weight R then resists correcting). N entries.
std::vector<Twist2> stage_feedforward(const std::vector<ReferenceSample>& refs);

// Qf for the last stage's reference twist (v_r, omega_r) (throws RiccatiError if the DARE fails).
Eigen::Matrix3d terminal_weight(const Weights& w, double v_r, double omega_r, double dt);

// terminal_weight of the last stage's twist, solved again only when that twist changes (a DARE a
// tick costs about 22 us; on a circle or a line the twist stays, on a figure eight it does not).
class TerminalWeightCache {
 public:
  const Eigen::Matrix3d& get(const Weights& w, const Twist2& last, double dt) {
    if (!valid_ || last.v != v_ || last.omega != omega_) {
      Qf_ = terminal_weight(w, last.v, last.omega, dt);
      v_ = last.v;
      omega_ = last.omega;
      valid_ = true;
    }
    return Qf_;
  }
  void clear() { valid_ = false; }

 private:
  Eigen::Matrix3d Qf_ = Eigen::Matrix3d::Identity();
  double v_ = 0.0, omega_ = 0.0;
  bool valid_ = false;
};

// |w_k| <= max_wheel_speed_radps on each wheel; |w_k - w_{k-1}| <= max_wheel_accel_radps2 dt, w_{-1}
// the wheel speeds applied last tick. Infinite: no such constraint.
struct Limits {
  double max_wheel_speed_radps = std::numeric_limits<double>::infinity();
  double max_wheel_accel_radps2 = std::numeric_limits<double>::infinity();
};

// The reference-frame error above.
Eigen::Vector3d reference_frame_error(const Pose2& robot, const Pose2& reference);

// Exact zero-order hold of the linearised error model over dt at (v_r, omega_r): with
// a = omega_r dt, S = dt sin(a)/a, C = dt (1 - cos a)/a, b1 = dt^2 (a - sin a)/a^2, b2 = dt^2 (1 - cos a)/a^2,
//     A = [cos a  sin a  v_r C; -sin a  cos a  v_r S; 0 0 1],   B = [S  v_r b1; -C  v_r b2; 0  dt]
// (B on du = (dv, domega)); the ratios by their series where |a| < 0.1.
struct ErrorStep {
  Eigen::Matrix3d A;
  Matrix32 B;
};
ErrorStep error_model_step(double v_r, double omega_r, double dt);

// The unicycle over dt with its twist u = (v, omega) held: the exact arc (as core
// integrate_unicycle, the heading not wrapped), and its Jacobians. With a = omega dt, s = sin(a)/a,
// c = (1 - cos a)/a and the world displacement D = R(theta) v dt (s, c):
//     x+ = x + D,  theta+ = theta + a;
//     dx+/dtheta = (-D_y, D_x),  dx+/dv = R(theta) dt (s, c),  dx+/domega = R(theta) v dt^2 (s'(a), c'(a)),
// s' = (a cos a - sin a)/a^2, c' = sin(a)/a - (1 - cos a)/a^2 (by their series where |a| < 0.1).
struct ArcStep {
  Eigen::Vector3d next;  // (x, y, theta)
  Eigen::Matrix3d A;     // d next / d state
  Matrix32 B;            // d next / d (v, omega)
};
ArcStep arc_step(const Eigen::Vector3d& state, const Eigen::Vector2d& twist, double dt);

// [w_left; w_right] = wheels_from_twist * [v; omega] (core/kinematics.h, eqs 16-17), and back.
Eigen::Matrix2d wheels_from_twist(const DiffDriveGeometry& g);
Eigen::Matrix2d twist_from_wheels(const DiffDriveGeometry& g);

// One horizon's linear(ised) problem in the deviations w_k (k = 0 .. N-1) from w_bar_k:
//     d_{k+1} = A_k d_k + B_k w_k + c_k,   d_0 given,
//     minimise sum_{k=1}^{N} |ebar_k + E_k d_k|^2_{Q_k} + sum_{k=0}^{N-1} |T (w_bar_k - w_ref_k + w_k)|^2_R
// with Q_k = diag(q) (k < N), Qf (k = N), T = twist_from_wheels, and the limits on the absolute
// wheel speeds w_bar_k + w_k. mpc_ltv: d = e, E = I, ebar = c = 0, w_bar = w_ref. nmpc: d the state
// deviation from the linearisation point, E the error's Jacobian, ebar the error there, c the gaps.
// The vectors indexed by stage have N entries (ebar[k], E[k] belong to d_{k+1}).
struct HorizonProblem {
  std::vector<Eigen::Matrix3d> A;
  std::vector<Matrix32> B;  // on the wheel-speed deviations
  std::vector<Eigen::Vector3d> c;
  std::vector<Eigen::Matrix3d> E;
  std::vector<Eigen::Vector3d> ebar;
  std::vector<Eigen::Vector2d> w_bar, w_ref;
  Eigen::Vector3d d0 = Eigen::Vector3d::Zero();
  Eigen::Vector2d w_prev = Eigen::Vector2d::Zero();  // applied last tick (within the speed limit)
  Eigen::Matrix3d Qf = Eigen::Matrix3d::Identity();  // the terminal weight
  void resize(int n);
  int horizon() const { return static_cast<int>(A.size()); }
};

// The condensed QP (states eliminated, d = Phi d_0 + Gamma W + gamma): variables W = (w_0, .., w_{N-1}),
// H = 2 (Gamma' E' Qbar E Gamma + Rbar), g = 2 (Gamma' E' Qbar r0 + Rbar rho), the speed limits as
// bounds, the acceleration limits as 2N rows (none when the limit is infinite).
solvers::QpProblem condense(const HorizonProblem& p, const Weights& w, const Limits& limits,
                            const DiffDriveGeometry& geometry, double dt);

// The previous solution moved one stage along the horizon, its last stage repeated (x, and the duals
// of the rows and the bounds the same way): the warm start of the next tick.
solvers::QpWarmStart shift_solution(const solvers::QpResult& previous);

// Whether a QP result may be used: solved, or stopped by the iteration limit at a point that is
// feasible (scaled primal residual <= 1e-9) and optimal to 1e-6 (scaled dual and complementarity
// residuals). The solver's interior point can stall short of its 1e-9 on degenerate vertices, where
// every wheel is at its speed limit and every rate row active too (a ramp at the acceleration limit
// that lands exactly on the speed limit); the inexact point is then far better than the fallback.
bool usable(const solvers::QpResult& r);

// The wheel speeds w clipped into the limits (the speed box, then the box of the rate limit around
// w_prev, which lies in the speed box): the QP's first input moves by at most the solver's tolerance.
Eigen::Vector2d clip_to_limits(const Eigen::Vector2d& w, const Eigen::Vector2d& w_prev, const Limits& limits,
                               double dt);
// w clipped into the speed box.
Eigen::Vector2d clip_speed(const Eigen::Vector2d& w, const Limits& limits);

// ---- parameters both controllers take ------------------------------------------------------------
// horizon, q_x, q_y, q_theta, r_v, r_omega, terminal, qf_scale, max_wheel_speed_radps (optional: the
// loop's clamp when not given), max_wheel_accel_radps2.
std::vector<ParamSpec> param_specs(const char* horizon_doc);
std::string check_params(const ParamSet& p);
Weights weights_from(const ParamSet& p);
// The speed limit: the key if given, else ControllerSetup::max_wheel_speed_radps (may be infinite).
Limits limits_from(const ParamSet& p, const ControllerSetup& setup);

}  // namespace trackbench::mpc
