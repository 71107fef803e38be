#include "controllers/graceful.h"

#include <algorithm>
#include <cmath>

#include "core/kinematics.h"

namespace trackbench {

EgoPolar ego_polar(const Pose2& robot, const Pose2& target) {
  const double dx = target.x - robot.x, dy = target.y - robot.y;
  const double los = std::atan2(dy, dx);
  return {std::hypot(dx, dy), wrap_angle(target.theta - los), wrap_angle(robot.theta - los)};
}

double graceful_curvature(const EgoPolar& e, double k_phi, double k_delta) {
  const double virtual_control = std::atan(-k_phi * e.phi);  // delta*
  const double kp = k_phi * e.phi;
  return -(k_delta * (e.delta - virtual_control) + (1.0 + k_phi / (1.0 + kp * kp)) * std::sin(e.delta)) / e.r;
}

Twist2 graceful_twist(const EgoPolar& e, const GracefulParams& p, const ControllerSetup& setup) {
  const double kappa = graceful_curvature(e, p.k_phi, p.k_delta);
  double v = p.v_linear_max / (1.0 + p.beta * std::pow(std::abs(kappa), p.lambda));
  v = std::min(v, p.v_linear_max * e.r / p.slowdown_radius);
  v = std::clamp(v, p.v_linear_min, p.v_linear_max);
  double w = kappa * v;
  if (std::abs(w) > p.v_angular_max) {
    w = std::copysign(p.v_angular_max, w);
    v = w / kappa;
  }
  if (std::isfinite(setup.max_wheel_speed_radps)) {
    const double v_wheels =
        setup.geometry.wheel_radius_m * setup.max_wheel_speed_radps / (1.0 + setup.geometry.half_track_m * std::abs(kappa));
    if (v > v_wheels) {
      v = v_wheels;
      w = kappa * v;
    }
  }
  return {v, w};
}

Command GracefulController::step(const Observation& obs) {
  const EgoPolar e = ego_polar(obs.pose, obs.preview.pose);
  // Below a micrometre the line of sight (hence phi and delta) is undefined: stop.
  if (e.r < 1e-6) return Command::from_twist({0.0, 0.0});
  return Command::from_twist(graceful_twist(e, p_, setup_));
}

ControllerEntry graceful_entry() {
  const GracefulParams def;
  ControllerEntry e;
  e.name = "graceful";
  e.summary = "Park and Kuipers' smooth control law (ICRA 2011) as Nav2's graceful controller, to the reference "
              "lookahead_time ahead";
  e.params = {
      ParamSpec::number("k_phi", def.k_phi, "",
                        "weight of the target's heading phi in the virtual control delta* = atan(-k_phi phi); 0: "
                        "a waypoint follower")
          .at_least(0),
      ParamSpec::number("k_delta", def.k_delta, "",
                        "rate of the fast subsystem: z = delta - delta* decays as z' = -k_delta (v/r) z")
          .greater_than(0),
      ParamSpec::number("beta", def.beta, "",
                        "v = v_linear_max / (1 + beta |kappa|^lambda): how fast the speed drops with the curvature")
          .at_least(0),
      ParamSpec::number("lambda", def.lambda, "", "the curvature's exponent in the speed rule (Nav2: >= 1)").at_least(1),
      ParamSpec::number("v_linear_min", def.v_linear_min, "m/s",
                        "least forward speed; above 0 a reference slower than it is overrun (Nav2: 0.1)")
          .at_least(0),
      ParamSpec::number("v_linear_max", def.v_linear_max, "m/s", "greatest forward speed").greater_than(0),
      ParamSpec::number("v_angular_max", def.v_angular_max, "rad/s",
                        "greatest yaw rate; above it v is lowered so that the curvature is kept")
          .greater_than(0),
      ParamSpec::number("slowdown_radius", def.slowdown_radius, "m",
                        "v <= v_linear_max r / slowdown_radius; = v_linear_max lookahead_time keeps the robot level "
                        "with the reference on a line")
          .greater_than(0),
      ParamSpec::number("lookahead_time", def.lookahead_time, "s",
                        "the target is the reference this far ahead of t (not in Nav2: it looks ahead by distance)")
          .greater_than(0),
  };
  e.check = [](const ParamSet& p) -> std::string {
    if (p.number("v_linear_min") > p.number("v_linear_max"))
      return "v_linear_min: must not exceed v_linear_max (" + format_value(p.number("v_linear_min")) + " > " +
             format_value(p.number("v_linear_max")) + ")";
    return "";
  };
  e.create = [](const ParamSet& p, const ControllerSetup& setup) -> std::unique_ptr<Controller> {
    GracefulParams g;
    g.k_phi = p.number("k_phi");
    g.k_delta = p.number("k_delta");
    g.beta = p.number("beta");
    g.lambda = p.number("lambda");
    g.v_linear_min = p.number("v_linear_min");
    g.v_linear_max = p.number("v_linear_max");
    g.v_angular_max = p.number("v_angular_max");
    g.slowdown_radius = p.number("slowdown_radius");
    g.lookahead_time = p.number("lookahead_time");
    return std::make_unique<GracefulController>(g, setup);
  };
  return e;
}

}  // namespace trackbench
