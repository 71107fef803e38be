// What the predictive controllers' tests share: an Observation with the reference horizon filled
// from a trajectory (as the simulator does), a robot placed at a given reference-frame error, and
// an independent finite-horizon LQR (the time-varying Riccati recursion) on the ZOH of
// lqr_design.h's tracking_error_model.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "controllers/controller.h"
#include "controllers/lqr_design.h"
#include "controllers/riccati.h"
#include "core/kinematics.h"
#include "core/trajectory.h"

namespace trackbench::testing {

inline Observation observe(const Trajectory& traj, double t, const Pose2& pose, const WheelSpeeds& wheels,
                           int samples, double dt) {
  Observation obs;
  obs.t = t;
  obs.pose = pose;
  obs.wheel_speeds = wheels;
  obs.reference = traj.sample(t);
  obs.preview = obs.reference;
  for (int i = 0; i < samples; ++i) obs.horizon.push_back(traj.sample(t + (i + 1) * dt));
  return obs;
}

// The pose whose reference-frame error against `ref` is e: p = p_r + R(theta_r) e_xy, theta = theta_r + e_theta.
inline Pose2 pose_at_error(const Pose2& ref, const Eigen::Vector3d& e) {
  const double c = std::cos(ref.theta), s = std::sin(ref.theta);
  return {ref.x + c * e(0) - s * e(1), ref.y + s * e(0) + c * e(1), wrap_angle(ref.theta + e(2))};
}

// The twists of stages 0 .. N-1: stage k's is the mean of the reference's at t + k dt and
// t + (k + 1) dt (the reference at t, then the horizon's samples).
inline std::vector<Twist2> stage_twists(const Observation& obs, int N) {
  std::vector<Twist2> out;
  for (int k = 0; k < N; ++k) {
    const Twist2& a = k == 0 ? obs.reference.twist : obs.horizon[static_cast<std::size_t>(k - 1)].twist;
    const Twist2& b = obs.horizon[static_cast<std::size_t>(k)].twist;
    out.push_back({0.5 * (a.v + b.v), 0.5 * (a.omega + b.omega)});
  }
  return out;
}

// Finite-horizon LQR of e_{k+1} = A_k e_k + B_k u_k (A_k, B_k the Van Loan ZOH of the linearised
// error model at stage k's twist), cost sum_{k=1}^{N-1} e'Qe + e_N' Qf e_N + sum_{k=0}^{N-1} u'Ru:
//     P_N = Qf,  K_k = (R + B_k' P_{k+1} B_k)^-1 B_k' P_{k+1} A_k,  P_k = Q + A_k' P_{k+1} (A_k - B_k K_k),
// returns K_0 (u_0 = -K_0 e_0).
inline Eigen::MatrixXd finite_horizon_gain(const std::vector<Twist2>& twists, double dt, const Eigen::MatrixXd& Q,
                                           const Eigen::MatrixXd& R, const Eigen::MatrixXd& Qf) {
  Eigen::MatrixXd P = Qf, K;
  for (int k = static_cast<int>(twists.size()) - 1; k >= 0; --k) {
    const ContinuousLinearSystem c = tracking_error_model(twists[k].v, twists[k].omega);
    const DiscreteLinearSystem d = zoh_discretize(c.A, c.B, dt);
    K = (R + d.B.transpose() * P * d.B).ldlt().solve(d.B.transpose() * P * d.A);
    P = Q + d.A.transpose() * P * (d.A - d.B * K);
  }
  return K;
}

}  // namespace trackbench::testing
