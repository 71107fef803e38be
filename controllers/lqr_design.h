// The two LQR designs of trackbench, as free functions on value types:
//   * the paper's LQR (section IV) read as a per-wheel speed servo with integral action on the
//     motor model (Ogata's servo form; see paper-notes: this is what reproduces K = [-0.7824 0.01]);
//   * the standard LQR on the linearised unicycle tracking-error model (the outer tracking loop).
#pragma once

#include <Eigen/Dense>

#include "controllers/riccati.h"
#include "core/motor_model.h"

namespace trackbench {

// ---- servo form -------------------------------------------------------------------------------
// Ogata, "Discrete-Time Control Systems", 2nd ed., section 6-6 (servo with integral control):
// augmented state xi = [x; v], v(k) = v(k-1) + r(k) - y(k), y = C x, so that
//     xi(k+1) = [G 0; -C G 1] xi(k) + [H; -C H] u(k) + [0; 1] r(k+1),
// and the law u(k) = -K x(k) + K_I v(k) comes from the LQR gain [K, -K_I] of the augmented pair.
struct ServoAugmented {
  Eigen::MatrixXd G;  // (n+1) x (n+1)
  Eigen::MatrixXd H;  // (n+1) x 1
};
// The output matrix used is `output_row` (1 x n); the paper-notes reading is C = [1 0] (state 1
// is the wheel speed), not the printed C = [0 1], which has zero DC gain and admits no servo.
ServoAugmented servo_augment(const Eigen::MatrixXd& G, const Eigen::MatrixXd& H,
                             const Eigen::MatrixXd& output_row);

struct ServoGains {
  Eigen::RowVectorXd K_state;  // 1 x n, acts on the motor state x (the paper's printed K)
  double K_integral = 0.0;     // K_I, acts on the integrator v (omitted by the paper)
  Eigen::MatrixXd S;           // Riccati solution of the augmented problem
  Eigen::VectorXcd closed_loop_poles;  // eig(G_aug - H_aug [K, -K_I])
  double residual = 0.0;               // dare_residual() of S
};
// q: weight on every augmented state (Q = q I_{n+1}); r: input weight (> 0).
// Throws RiccatiError (from the solver) when the design has no stabilising solution.
ServoGains design_servo_lqr(const MotorModelParams& motor, const Eigen::MatrixXd& output_row, double q,
                            double r);
// The same with Q and R given in full.
ServoGains design_servo_lqr(const MotorModelParams& motor, const Eigen::MatrixXd& output_row,
                            const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

// ---- tracking form ----------------------------------------------------------------------------
// Tracking error in the robot frame (Kanayama et al. 1990):
//     e = [e_x, e_y, e_theta],  e_x =  cos(th) (x_r - x) + sin(th) (y_r - y)   [m], along the robot
//                               e_y = -sin(th) (x_r - x) + cos(th) (y_r - y)   [m], to its left
//                               e_theta = wrap(th_r - th)                      [rad]
// with u_1 = v_r cos(e_theta) - v and u_2 = omega_r - omega its dynamics are
//     e_x' = omega e_y + u_1,  e_y' = -omega e_x + v_r sin(e_theta),  e_theta' = u_2,
// linearised about e = 0, u = 0:
//     e' = [0 w_r 0; -w_r 0 v_r; 0 0 0] e + [1 0; 0 0; 0 1] u.
struct ContinuousLinearSystem {
  Eigen::MatrixXd A;
  Eigen::MatrixXd B;
};
ContinuousLinearSystem tracking_error_model(double v_r_mps, double omega_r_radps);

struct TrackingGains {
  Eigen::MatrixXd K;  // 2 x 3: u = -K e
  DiscreteLinearSystem discrete;  // ZOH model at the control period
  Eigen::MatrixXd S;
  Eigen::VectorXcd closed_loop_poles;  // eig(Ad - Bd K)
  double residual = 0.0;               // dare_residual() of S
};
// Discretises the model at period_s (ZOH) and solves the DARE. Throws RiccatiError when the pair
// is not stabilisable (v_r = 0: the lateral error e_y cannot be reached).
TrackingGains design_tracking_lqr(double v_r_mps, double omega_r_radps, double period_s,
                                  const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

}  // namespace trackbench
