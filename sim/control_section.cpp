// The `control:` section's timing (sim/scenario_sections.h): the control period, checked against
// duration_s, and the deadline of a plugin's or Python controller's step.
#include "sim/control_period.h"
#include "sim/scenario_sections.h"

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

void load_control_section(const ParamSet& control, const YAML::Node& root, const Source& src, Scenario& sc) {
  sc.period_s = control.number("period_s");
  if (const auto bad = check_control_period(sc.duration_s, sc.period_s))
    src.fail(bad->key == "duration_s" ? child_of(root, "duration_s") : child_of(child_of(root, "control"), "period_s"),
             bad->key, bad->what);
  sc.step_timeout_s = control.number("step_timeout_s");
}

}  // namespace trackbench
