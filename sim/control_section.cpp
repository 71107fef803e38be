// The `control:` section's timing (sim/scenario_sections.h): the control period, checked against
// duration_s, the deadline of a plugin's or Python controller's step, and when a command takes
// effect (control.compute_delay: docs/physics.md, "Computation in the loop").
#include "sim/control_period.h"
#include "sim/scenario_sections.h"

#include <stdexcept>

namespace trackbench {

ParamSpec step_timeout_key() {
  return ParamSpec::number("step_timeout_s", 10.0, "s",
                           "how long a plugin's or Python controller's reset or step may take (wall clock): past "
                           "it the run ends with status controller_timeout (exit 5) and the outputs up to that "
                           "tick, and the program exits without waiting for the step (docs/outputs.md). The "
                           "built-in controllers are not timed. Generous by default: a bound on a hang, not a "
                           "real-time deadline")
      .greater_than(0)
      .at_most(86400);
}

std::vector<ParamSpec> compute_delay_keys() {
  std::vector<ParamSpec> keys;
  keys.push_back(ParamSpec::string("compute_delay", "none",
                                   "when the controller's command takes effect: none (at its tick, as if the step "
                                   "took no time), fixed (compute_delay_s later: part-way through the period, or "
                                   "in a later tick when longer; deterministic) or measured (the step's own "
                                   "wall-clock time: realistic, not deterministic); docs/physics.md")
                     .one_of({"none", "fixed", "measured"}));
  keys.push_back(ParamSpec::number("compute_delay_s", std::nullopt, "s", "the delay of compute_delay: fixed, at most 1 s")
                     .at_least(0)
                     .at_most(1)
                     .optional_key());
  return keys;
}

void load_control_section(const ParamSet& control, const YAML::Node& root, const Source& src, Scenario& sc) {
  sc.period_s = control.number("period_s");
  if (const auto bad = check_control_period(sc.duration_s, sc.period_s)) {
    // The line of the key to blame, or of the other one when the file leaves it to its default.
    const YAML::Node duration = child_of(root, "duration_s");
    const YAML::Node period = child_of(child_of(root, "control"), "period_s");
    const YAML::Node at = bad->key == "duration_s" ? (duration.IsDefined() ? duration : period)
                                                   : (period.IsDefined() ? period : duration);
    src.fail(at.IsDefined() ? at : root, bad->key, bad->what);
  }
  sc.step_timeout_s = control.number("step_timeout_s");
}

Scenario::ComputeDelay load_compute_delay(const ParamSet& control, const YAML::Node& control_node, const Scenario& sc,
                                          const Source& src) {
  using Mode = Scenario::ComputeDelay::Mode;
  Scenario::ComputeDelay d;
  const std::string& mode = control.string("compute_delay");
  d.mode = mode == "fixed" ? Mode::kFixed : mode == "measured" ? Mode::kMeasured : Mode::kNone;
  const YAML::Node mode_node = child_of(control_node, "compute_delay");
  if (d.mode == Mode::kFixed) {
    if (!control.has("compute_delay_s"))
      src.fail(mode_node, "control.compute_delay_s", "is needed with compute_delay: fixed (the delay in seconds)");
    d.fixed_s = control.number("compute_delay_s");
  } else if (control.has("compute_delay_s")) {
    src.fail(child_of(control_node, "compute_delay_s"), "control.compute_delay_s",
             "is only read with compute_delay: fixed (compute_delay is " + mode + ")");
  }
  if (d.mode == Mode::kNone) return d;
  if (sc.hil.string("mode") != "off")
    src.fail(mode_node, "control.compute_delay",
             "hil.mode is " + sc.hil.string("mode") + ": on hardware the computation's delay is real, not modelled");
  // A command that takes effect part-way through a period needs the motor between samples.
  for (const auto* motor : {&sc.motor, &plant_left_motor(sc), &plant_right_motor(sc)}) {
    try {
      (void)continuous_equivalent(*motor);
    } catch (const std::invalid_argument& e) {
      src.fail(mode_node, "control.compute_delay",
               std::string("needs the motor between its samples, and this motor model has no continuous "
                           "equivalent: ") + e.what());
    }
  }
  return d;
}

}  // namespace trackbench
