#include "controllers/mpc_common.h"

#include <algorithm>
#include <cmath>

#include "controllers/horizon.h"
#include "controllers/riccati.h"
#include "core/kinematics.h"

namespace trackbench::mpc {

Eigen::Vector3d reference_frame_error(const Pose2& robot, const Pose2& reference) {
  const double c = std::cos(reference.theta), s = std::sin(reference.theta);
  const double dx = robot.x - reference.x, dy = robot.y - reference.y;
  return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(robot.theta - reference.theta)};
}

namespace {

// sin(a)/a, (1 - cos a)/a, (a - sin a)/a^2, (1 - cos a)/a^2: by their alternating series
// sum (-1)^n a^(2n+p) / (2n+p+q)! for |a| < 0.1 (eight terms: the first left out is below 1e-20
// relative), where the closed forms lose digits to cancellation.
struct ArcRatios {
  double s, c, b1, b2;
};
ArcRatios arc_ratios(double a) {
  if (std::abs(a) >= 0.1) {
    const double sa = std::sin(a), ca = std::cos(a);
    return {sa / a, (1.0 - ca) / a, (a - sa) / (a * a), (1.0 - ca) / (a * a)};
  }
  // term(p, q) = sum_n (-1)^n a^(2n+p) / (2n+p+q)!
  auto series = [a](int p, int q) {
    double sum = 0.0, power = std::pow(a, p), fact = 1.0;
    for (int i = 2; i <= p + q; ++i) fact *= i;
    int m = p + q;
    for (int n = 0; n < 8; ++n) {
      sum += (n % 2 == 0 ? 1.0 : -1.0) * power / fact;
      power *= a * a;
      fact *= (m + 1) * (m + 2);
      m += 2;
    }
    return sum;
  };
  return {series(0, 1), series(1, 1), series(1, 2), series(0, 2)};
}

// s'(a) = sum_{n>=1} (-1)^n 2n a^(2n-1) / (2n+1)!,  c'(a) = sum_{n>=0} (-1)^n (2n+1) a^(2n) / (2n+2)!.
struct ArcSlopes {
  double ds, dc;
};
ArcSlopes arc_slopes(double a) {
  if (std::abs(a) >= 0.1) {
    const double sa = std::sin(a), ca = std::cos(a);
    return {(a * ca - sa) / (a * a), sa / a - (1.0 - ca) / (a * a)};
  }
  double ds = 0.0, dc = 0.0, fact_s = 6.0 /* 3! */, fact_c = 2.0 /* 2! */, pow_s = a, pow_c = 1.0;
  for (int n = 0; n < 8; ++n) {
    const double sign = n % 2 == 0 ? 1.0 : -1.0;
    // s' term n+1: (-1)^(n+1) 2(n+1) a^(2n+1) / (2n+3)!
    ds -= sign * 2.0 * (n + 1) * pow_s / fact_s;
    dc += sign * (2.0 * n + 1.0) * pow_c / fact_c;
    pow_s *= a * a;
    pow_c *= a * a;
    fact_s *= (2.0 * n + 4.0) * (2.0 * n + 5.0);
    fact_c *= (2.0 * n + 3.0) * (2.0 * n + 4.0);
  }
  return {ds, dc};
}

}  // namespace

ArcStep arc_step(const Eigen::Vector3d& state, const Eigen::Vector2d& twist, double dt) {
  const double v = twist(0), a = twist(1) * dt, th = state(2);
  const ArcRatios q = arc_ratios(a);
  const ArcSlopes d = arc_slopes(a);
  const double ct = std::cos(th), st = std::sin(th);
  const double bx = dt * q.s, by = dt * q.c;  // body displacement per unit v
  const double Dx = v * (ct * bx - st * by), Dy = v * (st * bx + ct * by);
  ArcStep out;
  out.next = Eigen::Vector3d(state(0) + Dx, state(1) + Dy, th + a);
  out.A << 1.0, 0.0, -Dy, 0.0, 1.0, Dx, 0.0, 0.0, 1.0;
  const double wx = v * dt * dt * d.ds, wy = v * dt * dt * d.dc;
  out.B << ct * bx - st * by, ct * wx - st * wy, st * bx + ct * by, st * wx + ct * wy, 0.0, dt;
  return out;
}

ErrorStep error_model_step(double v_r, double omega_r, double dt) {
  const double a = omega_r * dt;
  const ArcRatios q = arc_ratios(a);
  const double S = dt * q.s, C = dt * q.c, b1 = dt * dt * q.b1, b2 = dt * dt * q.b2;
  const double ca = std::cos(a), sa = std::sin(a);
  ErrorStep st;
  st.A << ca, sa, v_r * C, -sa, ca, v_r * S, 0.0, 0.0, 1.0;
  st.B << S, v_r * b1, -C, v_r * b2, 0.0, dt;
  return st;
}

Eigen::Matrix2d wheels_from_twist(const DiffDriveGeometry& g) {
  const double r = g.wheel_radius_m, b = g.half_track_m;
  Eigen::Matrix2d m;
  m << 1.0 / r, -b / r, 1.0 / r, b / r;
  return m;
}

Eigen::Matrix2d twist_from_wheels(const DiffDriveGeometry& g) {
  const double r = g.wheel_radius_m, b = g.half_track_m;
  Eigen::Matrix2d m;
  m << r / 2.0, r / 2.0, -r / (2.0 * b), r / (2.0 * b);
  return m;
}

std::vector<ReferenceSample> horizon_references(const Observation& obs, int n, double dt) {
  std::vector<ReferenceSample> refs{obs.reference};
  for (const ReferenceSample& r : complete_horizon(obs, n, dt)) refs.push_back(r);
  return refs;
}

std::vector<Twist2> stage_feedforward(const std::vector<ReferenceSample>& refs) {
  std::vector<Twist2> out;
  for (std::size_t k = 0; k + 1 < refs.size(); ++k)
    out.push_back({0.5 * (refs[k].twist.v + refs[k + 1].twist.v), 0.5 * (refs[k].twist.omega + refs[k + 1].twist.omega)});
  return out;
}

Eigen::Matrix3d terminal_weight(const Weights& w, double v_r, double omega_r, double dt) {
  if (!w.terminal_dare) return w.qf_scale * Eigen::Matrix3d(w.q.asDiagonal());
  const double v = std::abs(v_r) < w.min_design_speed_mps ? (v_r < 0 ? -1.0 : 1.0) * w.min_design_speed_mps : v_r;
  const ErrorStep st = error_model_step(v, omega_r, dt);
  return solve_dare(st.A, st.B, Eigen::Matrix3d(w.q.asDiagonal()), Eigen::Matrix2d(w.r.asDiagonal())).S;
}

void HorizonProblem::resize(int n) {
  const auto N = static_cast<std::size_t>(n);
  A.assign(N, Eigen::Matrix3d::Identity());
  B.assign(N, Matrix32::Zero());
  c.assign(N, Eigen::Vector3d::Zero());
  E.assign(N, Eigen::Matrix3d::Identity());
  ebar.assign(N, Eigen::Vector3d::Zero());
  w_bar.assign(N, Eigen::Vector2d::Zero());
  w_ref.assign(N, Eigen::Vector2d::Zero());
}

solvers::QpProblem condense(const HorizonProblem& p, const Weights& w, const Limits& limits,
                            const DiffDriveGeometry& geometry, double dt) {
  const int N = p.horizon();
  const int n = 2 * N;
  // EG = blockdiag(E) Gamma (3N x 2N, block (k, j) = E_k A_k..A_{j+1} B_j for j <= k, stage k+1's
  // error) and r0 = ebar + E (Phi d_0 + gamma), the error of W = 0.
  Eigen::MatrixXd EG = Eigen::MatrixXd::Zero(3 * N, n);
  Eigen::VectorXd r0(3 * N);
  Eigen::Vector3d free = p.d0;
  for (int k = 0; k < N; ++k) {
    free = p.A[k] * free + p.c[k];
    r0.segment<3>(3 * k) = p.ebar[k] + p.E[k] * free;
  }
  for (int j = 0; j < N; ++j) {
    Matrix32 G = p.B[j];
    for (int k = j; k < N; ++k) {
      if (k > j) G = p.A[k] * G;
      EG.block<3, 2>(3 * k, 2 * j) = p.E[k] * G;
    }
  }
  const Eigen::Matrix2d T = twist_from_wheels(geometry);
  const Eigen::Matrix2d Rw = T.transpose() * w.r.asDiagonal() * T;

  solvers::QpProblem qp;
  // Qbar EG: diag(q) on the stages before the last, the full Qf on the last.
  Eigen::MatrixXd QEG(3 * N, n);
  if (N > 1) QEG.topRows(3 * (N - 1)) = w.q.replicate(N - 1, 1).asDiagonal() * EG.topRows(3 * (N - 1));
  QEG.bottomRows<3>() = p.Qf * EG.bottomRows<3>();
  qp.H.noalias() = 2.0 * EG.transpose() * QEG;
  qp.g.noalias() = 2.0 * QEG.transpose() * r0;
  for (int k = 0; k < N; ++k) {
    qp.H.block<2, 2>(2 * k, 2 * k) += 2.0 * Rw;
    qp.g.segment<2>(2 * k) += 2.0 * Rw * (p.w_bar[k] - p.w_ref[k]);
  }
  qp.H = 0.5 * (qp.H + qp.H.transpose()).eval();

  if (std::isfinite(limits.max_wheel_speed_radps)) {
    qp.lb.resize(n);
    qp.ub.resize(n);
    const double m = limits.max_wheel_speed_radps;
    for (int k = 0; k < N; ++k) {
      qp.lb.segment<2>(2 * k) = Eigen::Vector2d::Constant(-m) - p.w_bar[k];
      qp.ub.segment<2>(2 * k) = Eigen::Vector2d::Constant(m) - p.w_bar[k];
    }
  }
  if (std::isfinite(limits.max_wheel_accel_radps2)) {
    // |(w_bar_k + w_k) - (w_bar_{k-1} + w_{k-1})| <= a dt, the stage before 0 being w_prev.
    const double step = limits.max_wheel_accel_radps2 * dt;
    qp.A = Eigen::MatrixXd::Zero(n, n);
    qp.l.resize(n);
    qp.u.resize(n);
    for (int k = 0; k < N; ++k) {
      const Eigen::Vector2d before = k == 0 ? p.w_prev : p.w_bar[k - 1];
      const Eigen::Vector2d offset = before - p.w_bar[k];
      for (int i = 0; i < 2; ++i) {
        const int row = 2 * k + i;
        qp.A(row, row) = 1.0;
        if (k > 0) qp.A(row, row - 2) = -1.0;
        qp.l(row) = offset(i) - step;
        qp.u(row) = offset(i) + step;
      }
    }
  } else {
    qp.A.resize(0, n);
    qp.l.resize(0);
    qp.u.resize(0);
  }
  return qp;
}

solvers::QpWarmStart shift_solution(const solvers::QpResult& previous) {
  auto shift = [](const Eigen::VectorXd& v) {
    Eigen::VectorXd out = v;
    const auto n = v.size();
    if (n >= 4) {
      out.head(n - 2) = v.tail(n - 2);
      out.tail(2) = v.tail(2);
    }
    return out;
  };
  return {shift(previous.x), shift(previous.y), shift(previous.z)};
}

bool usable(const solvers::QpResult& r) {
  if (r.status == solvers::QpStatus::solved) return true;
  return r.status == solvers::QpStatus::iteration_limit && r.x.allFinite() && r.residuals.primal_scaled <= 1e-9 &&
         r.residuals.dual_scaled <= 1e-6 && r.residuals.complementarity_scaled <= 1e-6;
}

Eigen::Vector2d clip_speed(const Eigen::Vector2d& w, const Limits& limits) {
  const double m = limits.max_wheel_speed_radps;
  return w.cwiseMax(-m).cwiseMin(m);
}

Eigen::Vector2d clip_to_limits(const Eigen::Vector2d& w, const Eigen::Vector2d& w_prev, const Limits& limits,
                               double dt) {
  const double m = limits.max_wheel_speed_radps, step = limits.max_wheel_accel_radps2 * dt;
  Eigen::Vector2d out;
  for (int i = 0; i < 2; ++i) {
    const double lo = std::max(-m, w_prev(i) - step), hi = std::min(m, w_prev(i) + step);
    out(i) = lo <= hi ? std::clamp(w(i), lo, hi) : std::clamp(w(i), -m, m);
  }
  return out;
}

std::vector<ParamSpec> param_specs(const char* horizon_doc) {
  return {
      ParamSpec::integer("horizon", 20, horizon_doc).at_least(1).at_most(400),
      ParamSpec::number("q_x", 10.0, "1/m^2", "weight on e_x, the error along the reference's heading (reference "
                        "frame), per stage").at_least(0),
      ParamSpec::number("q_y", 10.0, "1/m^2", "weight on e_y, the error to the reference's left, per stage").at_least(0),
      ParamSpec::number("q_theta", 1.0, "1/rad^2", "weight on e_theta = wrap(theta - theta_r), per stage").at_least(0),
      ParamSpec::number("r_v", 1.0, "s^2/m^2", "weight on v - v_r, the speed's deviation from the feedforward")
          .greater_than(0),
      ParamSpec::number("r_omega", 1.0, "s^2/rad^2", "weight on omega - omega_r").greater_than(0),
      ParamSpec::string("terminal", std::string("dare"),
                        "terminal weight Qf on the last error: dare, the DARE's solution of the last stage's "
                        "linearisation (the infinite-horizon LQR's cost to go; solved at |v_r| >= 0.01 m/s), or "
                        "scaled, qf_scale diag(q_x, q_y, q_theta)")
          .one_of({"dare", "scaled"}),
      ParamSpec::number("qf_scale", 10.0, "", "terminal: scaled: Qf = qf_scale Q").at_least(0),
      ParamSpec::number("max_wheel_speed_radps", std::nullopt, "rad/s",
                        "the plan keeps |v +- omega b| / r within this on each wheel; when not given, "
                        "control.max_wheel_speed_radps (the loop's clamp)")
          .greater_than(0)
          .optional_key(),
      ParamSpec::number("max_wheel_accel_radps2", 50.0, "rad/s^2",
                        "the plan changes each wheel's speed by at most this times control.period_s per tick, "
                        "from the wheel speeds commanded last tick (measured, at the first tick)")
          .greater_than(0),
  };
}

std::string check_params(const ParamSet& p) {
  // With Q = 0 on e_y or e_theta the DARE has a marginal mode it does not see: no stabilising solution.
  if (p.string("terminal") == "dare") {
    if (!(p.number("q_y") > 0.0)) return "q_y: must be > 0 with terminal: dare (the DARE leaves e_y alone)";
    if (!(p.number("q_theta") > 0.0)) return "q_theta: must be > 0 with terminal: dare (the DARE leaves e_theta alone)";
  }
  return "";
}

Weights weights_from(const ParamSet& p) {
  Weights w;
  w.q = Eigen::Vector3d(p.number("q_x"), p.number("q_y"), p.number("q_theta"));
  w.r = Eigen::Vector2d(p.number("r_v"), p.number("r_omega"));
  w.terminal_dare = p.string("terminal") == "dare";
  w.qf_scale = p.number("qf_scale");
  return w;
}

Limits limits_from(const ParamSet& p, const ControllerSetup& setup) {
  Limits l;
  l.max_wheel_speed_radps =
      p.has("max_wheel_speed_radps") ? p.number("max_wheel_speed_radps") : setup.max_wheel_speed_radps;
  l.max_wheel_accel_radps2 = p.number("max_wheel_accel_radps2");
  return l;
}

}  // namespace trackbench::mpc
