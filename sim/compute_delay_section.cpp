// control.compute_delay: when a command computed at a tick takes effect (docs/physics.md,
// "Computation in the loop").
#include "sim/scenario_sections.h"

#include <stdexcept>

namespace trackbench {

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
