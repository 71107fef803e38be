#include "controllers/lqr_tracking.h"

#include <cmath>

#include "controllers/frame_error.h"

namespace trackbench {

double lqr_design_speed(double v_r_mps, double min_speed_mps) {
  const double magnitude = std::max(std::abs(v_r_mps), min_speed_mps);
  return v_r_mps < 0.0 ? -magnitude : magnitude;
}

LqrTrackingController::LqrTrackingController(const LqrTrackingParams& p, double period_s)
    : p_(p), period_s_(period_s), Q_(p.q_diag.asDiagonal()), R_(p.r_diag.asDiagonal()) {}

void LqrTrackingController::design(double v_r, double omega_r) {
  K_ = design_tracking_lqr(lqr_design_speed(v_r, p_.min_design_speed_mps), omega_r, period_s_, Q_, R_).K;
  design_v_ = v_r;
  design_omega_ = omega_r;
  designed_ = true;
  ++gain_updates_;
}

void LqrTrackingController::reset(const Observation& first) {
  designed_ = false;
  gain_updates_ = 0;
  design(first.reference.twist.v, first.reference.twist.omega);
}

Command LqrTrackingController::step(const Observation& obs) {
  const Twist2& ref = obs.reference.twist;
  if (!designed_ || std::abs(ref.v - design_v_) > p_.regain_dv_mps ||
      std::abs(ref.omega - design_omega_) > p_.regain_domega_radps)
    design(ref.v, ref.omega);
  const RobotFrameError e = robot_frame_error(obs.pose, obs.reference.pose);
  const Eigen::Vector2d Ke = K_ * Eigen::Vector3d(e.ex, e.ey, e.etheta);
  return Command::from_twist({ref.v * std::cos(e.etheta) + Ke(0), ref.omega + Ke(1)});
}

ControllerEntry lqr_tracking_entry() {
  ControllerEntry e;
  e.name = "lqr_tracking";
  e.summary = "discrete LQR on the linearised unicycle tracking error, with v_r/omega_r feedforward";
  e.params = {
      ParamSpec::number_list("q", NumberList{0.98, 0.98, 0.98}, "",
                             "diagonal of Q on [e_x, e_y, e_theta] (robot frame); paper: 0.98 I3. "
                             "Larger tracks tighter and commands more")
          .with_length(3),
      ParamSpec::number_list("r", NumberList{30.2, 30.2}, "",
                             "diagonal of R on [v_r cos(e_theta) - v, omega_r - omega]; paper: 30.2")
          .with_length(2),
      ParamSpec::number("regain_dv_mps", 0.005, "m/s",
                        "recompute the gain when v_r departs from the design speed by more than this")
          .greater_than(0),
      ParamSpec::number("regain_domega_radps", 0.02, "rad/s",
                        "recompute the gain when omega_r departs from the design yaw rate by more than this")
          .greater_than(0),
      ParamSpec::number("min_design_speed_mps", 0.01, "m/s",
                        "the gain is designed for at least this speed: at v_r = 0 the lateral error "
                        "is uncontrollable in the linearisation and no LQR gain exists")
          .greater_than(0),
  };
  e.check = [](const ParamSet& p) -> std::string {
    const auto& q = p.number_list("q");
    for (size_t i = 0; i < q.size(); ++i)
      if (q[i] < 0.0) return "q: entry " + std::to_string(i) + " must be >= 0 (Q positive semi-definite)";
    const auto& r = p.number_list("r");
    for (size_t i = 0; i < r.size(); ++i)
      if (!(r[i] > 0.0)) return "r: entry " + std::to_string(i) + " must be > 0 (R positive definite)";
    // A zero weight on e_y or e_theta leaves a marginal mode unobservable: no stabilising solution.
    if (!(q[1] > 0.0)) return "q: the weight on e_y must be > 0, or the LQR leaves the lateral error alone";
    if (!(q[2] > 0.0)) return "q: the weight on e_theta must be > 0, or the LQR leaves the heading error alone";
    return "";
  };
  e.create = [](const ParamSet& p, const ControllerSetup& setup) -> std::unique_ptr<Controller> {
    LqrTrackingParams l;
    const auto& q = p.number_list("q");
    const auto& r = p.number_list("r");
    l.q_diag = Eigen::Vector3d(q[0], q[1], q[2]);
    l.r_diag = Eigen::Vector2d(r[0], r[1]);
    l.regain_dv_mps = p.number("regain_dv_mps");
    l.regain_domega_radps = p.number("regain_domega_radps");
    l.min_design_speed_mps = p.number("min_design_speed_mps");
    // Fail at creation, not at the first tick: the design at the slowest speed must exist.
    design_tracking_lqr(l.min_design_speed_mps, 0.0, setup.period_s, Eigen::Matrix3d(l.q_diag.asDiagonal()),
                        Eigen::Matrix2d(l.r_diag.asDiagonal()));
    return std::make_unique<LqrTrackingController>(l, setup.period_s);
  };
  return e;
}

}  // namespace trackbench
