// lqr_tracking: the standard LQR on the linearised unicycle tracking-error model, with feedforward
// of the reference speed and yaw rate. This is the outer tracking LQR that a user compares with
// the polar law (paper-notes: the paper's own "LQR" is the inner wheel-speed servo, lqr_servo).
//
// State (robot frame, controllers/frame_error.h): e = [e_x [m], e_y [m], e_theta [rad]].
// Input: u = [v_r cos(e_theta) - v, omega_r - omega]. Law: u = -K e, i.e.
//     v = v_r cos(e_theta) + (K e)_0,   omega = omega_r + (K e)_1,
// K from the DARE on the ZOH discretisation at the control period (controllers/lqr_design.h).
#pragma once

#include <Eigen/Dense>

#include "controllers/controller.h"
#include "controllers/lqr_design.h"

namespace trackbench {

struct LqrTrackingParams {
  Eigen::Vector3d q_diag{0.98, 0.98, 0.98};  // Q = diag(q_diag)
  Eigen::Vector2d r_diag{30.2, 30.2};        // R = diag(r_diag)
  // The gain is recomputed when the reference departs from the design point by more than these.
  double regain_dv_mps = 0.005;
  double regain_domega_radps = 0.02;
  // The linearisation loses the lateral error at v_r = 0 (not stabilisable): the design speed is
  // at least this, with the sign of v_r (zero counts as forward).
  double min_design_speed_mps = 0.01;
};

// The speed the gain is designed for: sign(v_r) max(|v_r|, min_speed).
double lqr_design_speed(double v_r_mps, double min_speed_mps);

class LqrTrackingController final : public Controller {
 public:
  LqrTrackingController(const LqrTrackingParams& p, double period_s);
  void reset(const Observation& first) override;
  Command step(const Observation& obs) override;

  const Eigen::MatrixXd& gain() const { return K_; }
  int gain_updates() const { return gain_updates_; }

 private:
  void design(double v_r, double omega_r);

  LqrTrackingParams p_;
  double period_s_;
  Eigen::MatrixXd Q_, R_, K_;
  double design_v_ = 0.0, design_omega_ = 0.0;
  bool designed_ = false;
  int gain_updates_ = 0;
};

ControllerEntry lqr_tracking_entry();

}  // namespace trackbench
