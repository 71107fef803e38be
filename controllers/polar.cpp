#include "controllers/polar.h"

#include <cmath>
#include <sstream>

#include "core/kinematics.h"

namespace trackbench {

PolarCoordinates polar_coordinates(const Pose2& robot, const Pose2& target) {
  const double dx = target.x - robot.x;
  const double dy = target.y - robot.y;
  PolarCoordinates pc;
  pc.rho = std::hypot(dx, dy);
  if (pc.rho == 0.0) {
    pc.alpha = 0.0;
    pc.beta = wrap_angle(target.theta - robot.theta);
    return pc;
  }
  const double bearing = std::atan2(dy, dx);
  pc.alpha = wrap_angle(bearing - robot.theta);
  pc.beta = wrap_angle(target.theta - bearing);
  return pc;
}

std::string siegwart_stability_problem(const PolarGains& g) {
  std::ostringstream msg;
  if (!(g.k_rho > 0.0)) {
    msg << "k_rho: Siegwart's stability condition k_rho > 0 fails (" << g.k_rho << ")";
  } else if (!(g.k_beta < 0.0)) {
    msg << "k_beta: Siegwart's stability condition k_beta < 0 fails (" << g.k_beta << ")";
  } else if (!(g.k_alpha - g.k_rho > 0.0)) {
    msg << "k_alpha: Siegwart's stability condition k_alpha - k_rho > 0 fails (" << g.k_alpha << " - "
        << g.k_rho << ")";
  }
  return msg.str();
}

Twist2 polar_law(const PolarCoordinates& pc, const PolarGains& g, bool reverse) {
  if (reverse && std::abs(pc.alpha) > M_PI / 2.0) {
    const double alpha_back = wrap_angle(pc.alpha - M_PI);
    const double beta_back = wrap_angle(pc.beta + M_PI);
    return {-g.k_rho * pc.rho, g.k_alpha * alpha_back + g.k_beta * beta_back};
  }
  return {g.k_rho * pc.rho, g.k_alpha * pc.alpha + g.k_beta * pc.beta};
}

Command PolarController::step(const Observation& obs) {
  return Command::from_twist(polar_law(polar_coordinates(obs.pose, obs.reference.pose), gains_, reverse_));
}

ControllerEntry polar_entry() {
  ControllerEntry e;
  e.name = "polar";
  e.summary = "the paper's polar-coordinates law (eqs 18-23), target = the moving reference point";
  e.params = {
      ParamSpec::number("k_rho", 0.2, "1/s", "v = k_rho rho (eq 22); paper eq 30: 0.2. Must be > 0"),
      ParamSpec::number("k_alpha", 0.39, "1/s",
                        "weight of the bearing alpha in omega (eq 23); paper: 0.39. Must exceed k_rho"),
      ParamSpec::number("k_beta", -0.1, "1/s",
                        "weight of beta (the target heading) in omega (eq 23); paper: -0.1. Must be < 0"),
      ParamSpec::boolean("reverse", false,
                         "drive backwards when the target is behind (|alpha| > pi/2) instead of turning "
                         "round; off in the paper"),
  };
  e.check = [](const ParamSet& p) {
    return siegwart_stability_problem({p.number("k_rho"), p.number("k_alpha"), p.number("k_beta")});
  };
  e.create = [](const ParamSet& p, const ControllerSetup&) -> std::unique_ptr<Controller> {
    return std::make_unique<PolarController>(
        PolarGains{p.number("k_rho"), p.number("k_alpha"), p.number("k_beta")}, p.boolean("reverse"));
  };
  return e;
}

}  // namespace trackbench
