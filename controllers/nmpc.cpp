#include "controllers/nmpc.h"

#include <cmath>
#include <limits>

#include "core/kinematics.h"

namespace trackbench {

namespace {

Eigen::Vector3d nmpc_state_of(const Pose2& p) { return {p.x, p.y, p.theta}; }
Pose2 nmpc_pose_of(const Eigen::Vector3d& x) { return {x(0), x(1), x(2)}; }

// The error's Jacobian in the state: blockdiag(R(theta_r)', 1).
Eigen::Matrix3d nmpc_error_jacobian(const Pose2& ref) {
  const double c = std::cos(ref.theta), s = std::sin(ref.theta);
  Eigen::Matrix3d E;
  E << c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0;
  return E;
}

// The shifted duals: one stage along, the last repeated (mpc_common.h shift_solution).
Eigen::VectorXd nmpc_shift(const Eigen::VectorXd& v) {
  Eigen::VectorXd out = v;
  const auto n = v.size();
  if (n >= 4) {
    out.head(n - 2) = v.tail(n - 2);
    out.tail(2) = v.tail(2);
  }
  return out;
}

}  // namespace

NmpcController::NmpcController(const NmpcParams& p, const ControllerSetup& setup)
    : p_(p),
      setup_(setup),
      to_wheels_(mpc::wheels_from_twist(setup.geometry)),
      to_twist_(mpc::twist_from_wheels(setup.geometry)) {
  problem_.resize(p_.horizon);
}

void NmpcController::reset(const Observation& first) {
  (void)first;
  have_plan_ = false;
  have_prev_ = false;
  terminal_.clear();
  qp_failures_ = 0;
  qp_inexact_ = 0;
  y_.resize(0);
  z_.resize(0);
}

std::vector<ReferenceSample> NmpcController::references(const Observation& obs) const {
  return mpc::horizon_references(obs, p_.horizon, setup_.period_s);
}

void NmpcController::initialise(const Observation& obs, const std::vector<Twist2>& ff) {
  const int N = p_.horizon;
  xbar_.assign(static_cast<std::size_t>(N + 1), nmpc_state_of(obs.pose));
  wbar_.assign(static_cast<std::size_t>(N), Eigen::Vector2d::Zero());
  for (int k = 0; k < N; ++k) {
    wbar_[k] = mpc::clip_speed(to_wheels_ * Eigen::Vector2d(ff[k].v, ff[k].omega), p_.limits);
    xbar_[k + 1] = mpc::arc_step(xbar_[k], to_twist_ * wbar_[k], setup_.period_s).next;
  }
  have_plan_ = true;
}

void NmpcController::shift_plan() {
  const int N = p_.horizon;
  for (int k = 0; k + 1 < N; ++k) wbar_[k] = wbar_[k + 1];
  for (int k = 0; k < N; ++k) xbar_[k] = xbar_[k + 1];
  xbar_[N] = mpc::arc_step(xbar_[N - 1], to_twist_ * wbar_[N - 1], setup_.period_s).next;
  y_ = nmpc_shift(y_);
  z_ = nmpc_shift(z_);
}

double NmpcController::iterate(const Observation& obs) {
  const int N = p_.horizon;
  const double dt = setup_.period_s;
  const std::vector<ReferenceSample> refs = references(obs);
  const std::vector<Twist2> ff = mpc::stage_feedforward(refs);
  if (!have_plan_) initialise(obs, ff);
  mpc::HorizonProblem& hp = problem_;
  for (int k = 0; k < N; ++k) {
    const mpc::ArcStep st = mpc::arc_step(xbar_[k], to_twist_ * wbar_[k], dt);
    hp.A[k] = st.A;
    hp.B[k] = st.B * to_twist_;
    hp.c[k] = st.next - xbar_[k + 1];
    const Pose2& r = refs[k + 1].pose;
    hp.E[k] = nmpc_error_jacobian(r);
    hp.ebar[k] = mpc::reference_frame_error(nmpc_pose_of(xbar_[k + 1]), r);
    hp.w_bar[k] = wbar_[k];
    hp.w_ref[k] = to_wheels_ * Eigen::Vector2d(ff[k].v, ff[k].omega);
  }
  const Twist2& last = ff.back();
  hp.Qf = terminal_.get(p_.weights, last, dt);
  hp.d0 = nmpc_state_of(obs.pose) - xbar_[0];
  hp.d0(2) = wrap_angle(hp.d0(2));
  if (!have_prev_) w_prev_ = mpc::clip_speed({obs.wheel_speeds.left, obs.wheel_speeds.right}, p_.limits);
  hp.w_prev = w_prev_;

  const solvers::QpProblem qp = mpc::condense(hp, p_.weights, p_.limits, setup_.geometry, dt);
  // The step is near zero once the plan is converged; the duals carry the active set.
  solvers::QpWarmStart warm{Eigen::VectorXd::Zero(2 * N), y_, z_};
  last_ = solver_.solve(qp, warm);
  if (!mpc::usable(last_)) {
    ++qp_failures_;
    return std::numeric_limits<double>::infinity();
  }
  if (last_.status != solvers::QpStatus::solved) ++qp_inexact_;
  y_ = last_.y;
  z_ = last_.z;
  // The full step: d by the linearised dynamics, then the plan moves by (d, w).
  double size = 0.0;
  Eigen::Vector3d d = hp.d0;
  for (int k = 0; k < N; ++k) {
    const Eigen::Vector2d w = last_.x.segment<2>(2 * k);
    size = std::max({size, w.cwiseAbs().maxCoeff(), d.cwiseAbs().maxCoeff()});
    xbar_[k] += d;
    wbar_[k] += w;
    d = hp.A[k] * d + hp.B[k] * w + hp.c[k];
  }
  xbar_[N] += d;
  return std::max(size, d.cwiseAbs().maxCoeff());
}

double NmpcController::cost(const Observation& obs) const {
  const int N = p_.horizon;
  const std::vector<ReferenceSample> refs = references(obs);
  const std::vector<Twist2> ff = mpc::stage_feedforward(refs);
  const Eigen::Matrix3d Q = p_.weights.q.asDiagonal();
  const Eigen::Matrix2d R = p_.weights.r.asDiagonal();
  const Eigen::Matrix3d Qf = mpc::terminal_weight(p_.weights, ff.back().v, ff.back().omega, setup_.period_s);
  Eigen::Vector3d x = nmpc_state_of(obs.pose);
  double J = 0.0;
  for (int k = 0; k < N; ++k) {
    const Eigen::Vector2d u = to_twist_ * wbar_[k];
    const Eigen::Vector2d du = u - Eigen::Vector2d(ff[k].v, ff[k].omega);
    J += du.dot(R * du);
    x = mpc::arc_step(x, u, setup_.period_s).next;
    const Eigen::Vector3d e = mpc::reference_frame_error(nmpc_pose_of(x), refs[k + 1].pose);
    J += e.dot((k == N - 1 ? Qf : Q) * e);
  }
  return J;
}

Command NmpcController::step(const Observation& obs) {
  const double dt = setup_.period_s;
  if (have_plan_) shift_plan();
  for (int i = 0; i < p_.sqp_iterations; ++i) {
    const double size = iterate(obs);
    if (size <= 1e-10 || !std::isfinite(size)) break;  // converged, or the QP failed (the plan kept)
  }
  const Eigen::Vector2d w = mpc::clip_to_limits(wbar_[0], w_prev_, p_.limits, dt);
  w_prev_ = w;
  have_prev_ = true;
  return Command::from_wheels({w(0), w(1)});
}

ControllerEntry nmpc_entry() {
  ControllerEntry e;
  e.name = "nmpc";
  e.summary = "nonlinear MPC of the unicycle: multiple shooting on the exact arc, one Gauss-Newton SQP "
              "iteration per tick (real-time iteration), mpc_ltv's weights and limits (docs/controllers.md)";
  e.params = mpc::param_specs("prediction horizon N in control periods (the QP has 2N variables)");
  e.params.push_back(ParamSpec::integer("sqp_iterations", 1,
                                        "Gauss-Newton iterations per tick: 1 is the real-time iteration (one QP per "
                                        "tick); more iterate until the step is below 1e-10 or this many")
                         .at_least(1)
                         .at_most(50));
  e.check = mpc::check_params;
  e.create = [](const ParamSet& p, const ControllerSetup& setup) -> std::unique_ptr<Controller> {
    NmpcParams m;
    m.horizon = static_cast<int>(p.integer("horizon"));
    m.sqp_iterations = static_cast<int>(p.integer("sqp_iterations"));
    m.weights = mpc::weights_from(p);
    m.limits = mpc::limits_from(p, setup);
    mpc::terminal_weight(m.weights, 0.0, 0.0, setup.period_s);
    return std::make_unique<NmpcController>(m, setup);
  };
  return e;
}

}  // namespace trackbench
