// The `metrics:` section: where the tracking window lies, and the settling and goal bands.
#include <cmath>

#include "sim/scenario_sections.h"

namespace trackbench {

Scenario::MetricSettings load_metrics_section(const ParamSet& keys, double duration_s, const YAML::Node& node,
                                              const Source& src) {
  Scenario::MetricSettings m;
  // The approach from the start pose is not tracking: by default the window leaves out the first
  // quarter of the run, the same ticks for every entry of a comparison (docs/outputs.md, "The
  // tracking window", says why a quarter, with the figures of the shipped scenarios).
  // Not written into the resolved file when not given: the rule, applied again to its
  // duration_s, gives the same window, and a --set duration_s on it moves the window along.
  const bool start_given = keys.has("window_start_s");
  m.window_start_s = start_given ? keys.number("window_start_s") : kDefaultApproachFraction * duration_s;
  m.window_end_s = keys.number("window_end_s");
  m.settle_threshold_m = keys.number("settle_threshold_m");
  m.settle_hold_s = keys.number("settle_hold_s");
  m.goal_tolerance_m = keys.number("goal_tolerance_m");
  if (m.window_start_s >= duration_s) {
    const YAML::Node at = child_of(node, "window_start_s");
    src.fail(at, "metrics.window_start_s",
             "must be less than duration_s (" + format_value(duration_s) + " s): the window would hold no tick");
  }
  if (m.window_end_s > 0.0 && m.window_end_s <= m.window_start_s) {
    const YAML::Node at = child_of(node, "window_end_s");
    src.fail(at, "metrics.window_end_s",
             "must be greater than window_start_s (" + format_value(m.window_start_s) + " s" +
                 (start_given ? "" : ", a quarter of duration_s when not given") + "), or 0 for the end of the run");
  }
  return m;
}

}  // namespace trackbench
