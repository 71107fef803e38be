// mpc_ltv: linear time-varying MPC on the unicycle's tracking error (docs/controllers.md).
//
// Each tick: the reference over the horizon (Observation::horizon, completed by complete_horizon),
// the error model linearised about each stage's feedforward (the mean of the reference twists at
// its two ends, mpc_common.h stage_feedforward) and held over the control period
// (mpc_common.h: e_{k+1} = A_k e_k + B_k du_k, reference frame), the condensed QP of
//     min sum_{k=1}^{N-1} e_k' Q e_k + e_N' Qf e_N + sum_{k=0}^{N-1} du_k' R du_k
//     s.t. |w_k| <= max_wheel_speed_radps,  |w_k - w_{k-1}| <= max_wheel_accel_radps2 dt
// in the wheel speeds w_k = w_ref_k + (deviation), solved by solvers::DenseQpSolver warm-started from
// the previous solution shifted one stage. The first input is commanded as wheel speeds, clipped
// into the limits (a change of at most the solver's tolerance).
//
// When the QP is not solved (any status but solved) the controller commands this tick's
// feedforward plus the deviation the previous plan had for this tick (its stage 1), or the plain
// feedforward when there is no plan, clipped into the limits, and counts it (qp_failures()).
#pragma once

#include <Eigen/Dense>

#include "controllers/controller.h"
#include "controllers/mpc_common.h"
#include "solvers/dense_qp.h"

namespace trackbench {

struct MpcLtvParams {
  int horizon = 20;
  mpc::Weights weights;
  mpc::Limits limits;
};

class MpcLtvController final : public Controller {
 public:
  MpcLtvController(const MpcLtvParams& p, const ControllerSetup& setup);
  void reset(const Observation& first) override;
  Command step(const Observation& obs) override;
  int preview_samples() const override { return p_.horizon; }

  int qp_failures() const { return qp_failures_; }
  // Solves stopped by the iteration limit but used (mpc::usable).
  int qp_inexact() const { return qp_inexact_; }
  const solvers::QpResult& last_result() const { return last_; }
  // The problem of the last step (for tests and the benchmark).
  const mpc::HorizonProblem& last_problem() const { return problem_; }

 private:
  MpcLtvParams p_;
  ControllerSetup setup_;
  Eigen::Matrix2d to_wheels_;
  solvers::DenseQpSolver solver_;
  mpc::HorizonProblem problem_;
  solvers::QpResult last_;   // the last solve's result
  solvers::QpResult plan_;   // the last plan (shifted on a failure)
  bool have_plan_ = false;
  bool have_prev_ = false;
  Eigen::Vector2d w_prev_ = Eigen::Vector2d::Zero();
  mpc::TerminalWeightCache terminal_;
  int qp_failures_ = 0;
  int qp_inexact_ = 0;
};

ControllerEntry mpc_ltv_entry();

}  // namespace trackbench
