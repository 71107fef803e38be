#include "controllers/open_loop.h"

#include <algorithm>

namespace trackbench {

std::pair<double, double> open_loop_value(const OpenLoopParams& p, double t_s) {
  double prev_a = 0.0, prev_b = 0.0;  // the robot starts at rest
  double a = 0.0, b = 0.0;
  for (const auto& row : p.schedule) {
    if (t_s < row[0]) break;
    prev_a = a;
    prev_b = b;
    const double blend = p.ramp_s > 0.0 ? std::min(1.0, (t_s - row[0]) / p.ramp_s) : 1.0;
    a = prev_a + blend * (row[1] - prev_a);
    b = prev_b + blend * (row[2] - prev_b);
  }
  return {a, b};
}

namespace {

class OpenLoop final : public Controller {
 public:
  explicit OpenLoop(OpenLoopParams p) : p_(std::move(p)) {}
  Command step(const Observation& obs) override {
    const auto [a, b] = open_loop_value(p_, obs.t);
    return p_.wheel_speeds ? Command::from_wheels({a, b}) : Command::from_twist({a, b});
  }

 private:
  OpenLoopParams p_;
};

}  // namespace

ControllerEntry open_loop_entry() {
  ControllerEntry e;
  e.name = "open_loop";
  e.summary = "fixed schedule of (v, omega) or wheel speeds; ignores the measurement";
  e.params = {
      ParamSpec::string("mode", std::string("twist"),
                        "twist: rows are (v [m/s], omega [rad/s]); wheel_speeds: rows are (left, right) [rad/s]")
          .one_of({"twist", "wheel_speeds"}),
      ParamSpec::number_matrix("schedule", NumberMatrix{{0.0, 0.0, 0.0}}, "s, then m/s, rad/s or rad/s",
                               "rows [t_start_s, a, b] in increasing t_start_s; each holds until the next row")
          .with_shape(-1, 3),
      ParamSpec::number("ramp_s", 0.0, "s",
                        "linear transition between successive rows (and from rest at the first); "
                        "0 steps at once")
          .at_least(0),
  };
  e.check = [](const ParamSet& p) -> std::string {
    const auto& rows = p.number_matrix("schedule");
    if (rows.front()[0] < 0.0) return "schedule: the first row must start at t >= 0";
    for (size_t i = 1; i < rows.size(); ++i)
      if (!(rows[i][0] > rows[i - 1][0]))
        return "schedule: row " + std::to_string(i) + " starts no later than the row before it";
    return "";
  };
  e.create = [](const ParamSet& p, const ControllerSetup&) {
    OpenLoopParams o;
    o.wheel_speeds = p.string("mode") == "wheel_speeds";
    o.schedule = p.number_matrix("schedule");
    o.ramp_s = p.number("ramp_s");
    return std::make_unique<OpenLoop>(std::move(o));
  };
  return e;
}

}  // namespace trackbench
