#include "controllers/mpc_ltv.h"


namespace trackbench {

MpcLtvController::MpcLtvController(const MpcLtvParams& p, const ControllerSetup& setup)
    : p_(p), setup_(setup), to_wheels_(mpc::wheels_from_twist(setup.geometry)) {
  problem_.resize(p_.horizon);
}

void MpcLtvController::reset(const Observation& first) {
  (void)first;
  have_plan_ = false;
  have_prev_ = false;
  terminal_.clear();
  qp_failures_ = 0;
  qp_inexact_ = 0;
}

Command MpcLtvController::step(const Observation& obs) {
  const int N = p_.horizon;
  const double dt = setup_.period_s;
  const std::vector<Twist2> ff = mpc::stage_feedforward(mpc::horizon_references(obs, N, dt));
  const Eigen::Matrix2d B_to_twist = mpc::twist_from_wheels(setup_.geometry);
  mpc::HorizonProblem& hp = problem_;
  for (int k = 0; k < N; ++k) {
    // Stage k runs from t + k dt to t + (k + 1) dt, linearised at its feedforward.
    const Twist2& u = ff[static_cast<std::size_t>(k)];
    const mpc::ErrorStep st = mpc::error_model_step(u.v, u.omega, dt);
    hp.A[k] = st.A;
    hp.B[k] = st.B * B_to_twist;
    hp.w_ref[k] = to_wheels_ * Eigen::Vector2d(u.v, u.omega);
    hp.w_bar[k] = hp.w_ref[k];
  }
  const Twist2& last = ff.back();
  hp.Qf = terminal_.get(p_.weights, last, dt);
  hp.d0 = mpc::reference_frame_error(obs.pose, obs.reference.pose);
  // The input before this one: the last command, or at the first tick the measured wheel speeds.
  if (!have_prev_) w_prev_ = mpc::clip_speed({obs.wheel_speeds.left, obs.wheel_speeds.right}, p_.limits);
  hp.w_prev = w_prev_;

  const solvers::QpProblem qp = mpc::condense(hp, p_.weights, p_.limits, setup_.geometry, dt);
  last_ = have_plan_ ? solver_.solve(qp, mpc::shift_solution(plan_)) : solver_.solve(qp);
  Eigen::Vector2d w;
  if (mpc::usable(last_)) {
    if (last_.status != solvers::QpStatus::solved) ++qp_inexact_;
    plan_ = last_;
    have_plan_ = true;
    w = hp.w_ref[0] + last_.x.head<2>();
  } else {
    ++qp_failures_;
    if (have_plan_) {
      const solvers::QpWarmStart shifted = mpc::shift_solution(plan_);
      plan_.x = shifted.x;
      plan_.y = shifted.y;
      plan_.z = shifted.z;
      w = hp.w_ref[0] + plan_.x.head<2>();
    } else {
      w = hp.w_ref[0];
    }
  }
  w = mpc::clip_to_limits(w, w_prev_, p_.limits, dt);
  w_prev_ = w;
  have_prev_ = true;
  return Command::from_wheels({w(0), w(1)});
}

ControllerEntry mpc_ltv_entry() {
  ControllerEntry e;
  e.name = "mpc_ltv";
  e.summary = "linear time-varying MPC on the reference-frame tracking error, condensed QP with wheel-speed "
              "and wheel-acceleration limits (docs/controllers.md)";
  e.params = mpc::param_specs("prediction horizon N in control periods (the QP has 2N variables)");
  e.check = mpc::check_params;
  e.create = [](const ParamSet& p, const ControllerSetup& setup) -> std::unique_ptr<Controller> {
    MpcLtvParams m;
    m.horizon = static_cast<int>(p.integer("horizon"));
    m.weights = mpc::weights_from(p);
    m.limits = mpc::limits_from(p, setup);
    // Fail at creation, not at the first tick: the terminal weight at the slowest speed must exist.
    mpc::terminal_weight(m.weights, 0.0, 0.0, setup.period_s);
    return std::make_unique<MpcLtvController>(m, setup);
  };
  return e;
}

}  // namespace trackbench
