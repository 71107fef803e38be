// An example controller plugin: the paper's polar-coordinates law (Cornejo et al. 2018, eqs
// 18-23) written out in full, plus a proportional wheel-speed loop, registered with trackbench
// from a shared library. Build it against an installed trackbench (see CMakeLists.txt here and
// docs/writing-a-controller.md), list it in a scenario under `plugins:`, and name its entries:
//
//   plugins: [build/polar_plugin.so]
//   controller: {name: plugin_polar, k_rho: 0.2, k_alpha: 0.39, k_beta: -0.1}
//
// The arithmetic is the built-in `polar`'s, operation for operation, so the two give
// byte-identical trajectory.csv files (tests/plugins checks it).
#include <cmath>
#include <memory>
#include <sstream>

#include <trackbench/plugins/plugin.h>  // as outside the tree: the installed package's form

namespace {

using trackbench::Command;
using trackbench::Observation;
using trackbench::ParamSet;
using trackbench::ParamSpec;

// (-pi, pi]
double wrap(double angle_rad) {
  double wrapped = std::remainder(angle_rad, 2.0 * M_PI);
  if (wrapped <= -M_PI) wrapped += 2.0 * M_PI;
  return wrapped;
}

class PolarLaw final : public trackbench::Controller {
 public:
  PolarLaw(double k_rho, double k_alpha, double k_beta) : k_rho_(k_rho), k_alpha_(k_alpha), k_beta_(k_beta) {}

  Command step(const Observation& obs) override {
    // Eqs 18-20 with the goal frame on the moving reference point.
    const double dx = obs.reference.pose.x - obs.pose.x;
    const double dy = obs.reference.pose.y - obs.pose.y;
    const double rho = std::hypot(dx, dy);
    double alpha = 0.0, beta = wrap(obs.reference.pose.theta - obs.pose.theta);
    if (rho != 0.0) {
      const double bearing = std::atan2(dy, dx);
      alpha = wrap(bearing - obs.pose.theta);
      beta = wrap(obs.reference.pose.theta - bearing);
    }
    // Eqs 22, 23.
    return Command::from_twist({k_rho_ * rho, k_alpha_ * alpha + k_beta_ * beta});
  }

 private:
  double k_rho_, k_alpha_, k_beta_;
};

// u = desired + k_p (desired - measured): a feed-forward of the desired speed (the paper's motor
// has a DC gain of 1) and a proportional correction.
class ProportionalWheelLoop final : public trackbench::WheelSpeedLoop {
 public:
  explicit ProportionalWheelLoop(double k_p) : k_p_(k_p) {}
  double step(const trackbench::WheelLoopInput& in) override {
    return in.desired_radps + k_p_ * (in.desired_radps - in.measured_radps);
  }

 private:
  double k_p_;
};

trackbench::ControllerEntry polar_entry() {
  trackbench::ControllerEntry e;
  e.name = "plugin_polar";
  e.summary = "the paper's polar-coordinates law (eqs 18-23), from the example plugin";
  e.params = {
      ParamSpec::number("k_rho", 0.2, "1/s", "v = k_rho rho (eq 22); paper: 0.2"),
      ParamSpec::number("k_alpha", 0.39, "1/s", "weight of the bearing alpha in omega (eq 23); paper: 0.39"),
      ParamSpec::number("k_beta", -0.1, "1/s", "weight of beta in omega (eq 23); paper: -0.1"),
  };
  // Siegwart's local stability conditions, as for the built-in.
  e.check = [](const ParamSet& p) -> std::string {
    std::ostringstream msg;
    if (!(p.number("k_rho") > 0.0)) msg << "k_rho: must be > 0 for stability (" << p.number("k_rho") << ")";
    else if (!(p.number("k_beta") < 0.0)) msg << "k_beta: must be < 0 for stability (" << p.number("k_beta") << ")";
    else if (!(p.number("k_alpha") > p.number("k_rho")))
      msg << "k_alpha: must exceed k_rho for stability (" << p.number("k_alpha") << ")";
    return msg.str();
  };
  e.create = [](const ParamSet& p, const trackbench::ControllerSetup&) -> std::unique_ptr<trackbench::Controller> {
    return std::make_unique<PolarLaw>(p.number("k_rho"), p.number("k_alpha"), p.number("k_beta"));
  };
  return e;
}

trackbench::WheelLoopEntry proportional_entry() {
  trackbench::WheelLoopEntry e;
  e.name = "plugin_p";
  e.summary = "desired-speed feed-forward plus a proportional correction, from the example plugin";
  e.params = {ParamSpec::number("k_p", 0.5, "", "proportional gain on the wheel-speed error").at_least(0).at_most(10)};
  e.create = [](const ParamSet& p, const trackbench::WheelLoopSetup&) -> std::unique_ptr<trackbench::WheelSpeedLoop> {
    return std::make_unique<ProportionalWheelLoop>(p.number("k_p"));
  };
  return e;
}

}  // namespace

TRACKBENCH_PLUGIN(registrar) {
  registrar.add_controller(polar_entry());
  registrar.add_wheel_loop(proportional_entry());
}
