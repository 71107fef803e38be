// nmpc: nonlinear MPC of the kinematic unicycle by multiple shooting, Gauss-Newton SQP in
// real-time-iteration form (docs/controllers.md).
//
// The optimal control problem over N stages of the control period dt:
//     min  sum_{k=1}^{N-1} e(x_k, r_k)' Q e(x_k, r_k) + e(x_N, r_N)' Qf e(x_N, r_N)
//          + sum_{k=0}^{N-1} du_k' R du_k,              du_k = T w_k - (stage k's feedforward)
//     s.t. x_0 = the measured pose,  x_{k+1} = F(x_k, T w_k)  (the exact arc, mpc_common.h arc_step),
//          |w_k| <= max_wheel_speed_radps,  |w_k - w_{k-1}| <= max_wheel_accel_radps2 dt
// with e the reference-frame error of mpc_common.h, w_k the wheel speeds, T their twist; the
// weights, Qf and the limits exactly as mpc_ltv's.
//
// One Gauss-Newton iteration (iterate): linearise F and e at the plan (xbar_k, wbar_k), with the
// shooting gaps c_k = F(xbar_k, T wbar_k) - xbar_{k+1} and d_0 = x_0 - xbar_0 (the initial value
// embedding), condense the QP in the input steps (mpc_common.h condense), take the full step. The
// real-time iteration does one per tick, on the previous plan shifted by one stage (its last input
// held, its last state simulated on); the first plan is the feedforward simulated from the pose.
// Iterated at a fixed observation the steps converge to a KKT point of the problem above (the
// Gauss-Newton Hessian changes the steps, not the stationarity conditions).
//
// A QP that is not solved leaves the (shifted) plan as it was: its first input is commanded, clipped
// into the limits, and the failure is counted (qp_failures()).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "controllers/controller.h"
#include "controllers/mpc_common.h"
#include "solvers/dense_qp.h"

namespace trackbench {

struct NmpcParams {
  int horizon = 20;
  // Gauss-Newton iterations per tick: 1 is the real-time iteration; more iterate until the step is
  // below 1e-10 or this many (the converged controller the tests compare RTI with).
  int sqp_iterations = 1;
  mpc::Weights weights;
  mpc::Limits limits;
};

class NmpcController final : public Controller {
 public:
  NmpcController(const NmpcParams& p, const ControllerSetup& setup);
  void reset(const Observation& first) override;
  Command step(const Observation& obs) override;
  int preview_samples() const override { return p_.horizon; }

  // One Gauss-Newton iteration on the current plan for `obs` (no shift; the plan is initialised
  // first if there is none). Returns the step's size, max |w| and |d| (inf when the QP failed).
  double iterate(const Observation& obs);
  // The objective above of the current plan's inputs, its states simulated from obs.pose.
  double cost(const Observation& obs) const;

  const std::vector<Eigen::Vector3d>& plan_states() const { return xbar_; }  // N + 1
  const std::vector<Eigen::Vector2d>& plan_inputs() const { return wbar_; }  // N wheel speeds
  int qp_failures() const { return qp_failures_; }
  // Solves stopped by the iteration limit but used (mpc::usable).
  int qp_inexact() const { return qp_inexact_; }
  const solvers::QpResult& last_result() const { return last_; }

 private:
  void initialise(const Observation& obs, const std::vector<Twist2>& ff);
  void shift_plan();
  std::vector<ReferenceSample> references(const Observation& obs) const;  // r_0 .. r_N

  NmpcParams p_;
  ControllerSetup setup_;
  Eigen::Matrix2d to_wheels_, to_twist_;
  solvers::DenseQpSolver solver_;
  mpc::HorizonProblem problem_;
  solvers::QpResult last_;
  std::vector<Eigen::Vector3d> xbar_;
  std::vector<Eigen::Vector2d> wbar_;
  Eigen::VectorXd y_, z_;  // the last QP's duals (the warm start's active set)
  bool have_plan_ = false;
  bool have_prev_ = false;
  Eigen::Vector2d w_prev_ = Eigen::Vector2d::Zero();
  mpc::TerminalWeightCache terminal_;
  int qp_failures_ = 0;
  int qp_inexact_ = 0;
};

ControllerEntry nmpc_entry();

}  // namespace trackbench
