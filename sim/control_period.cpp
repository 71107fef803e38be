#include "sim/control_period.h"

#include <algorithm>
#include <cmath>

#include "core/params.h"

namespace trackbench {

std::optional<PeriodProblem> check_control_period(double duration_s, double period_s) {
  const double ticks = duration_s / period_s;
  if (!std::isfinite(ticks) || ticks > kMaxControlTicks)
    return PeriodProblem{"control.period_s",
                         "duration_s / control.period_s = " + format_value(duration_s) + " s / " +
                             format_value(period_s) + " s is " +
                             (std::isfinite(ticks) ? format_value(ticks) : std::string("beyond any number of")) +
                             " control ticks, more than the " + format_value(kMaxControlTicks) +
                             " a run may take (docs/scenario-keys.md)"};
  if (ticks < 1.0 - 1e-9)
    return PeriodProblem{"control.period_s", "longer than duration_s (" + format_value(duration_s) +
                                                 " s): the run would take no control tick"};
  if (std::abs(ticks - std::round(ticks)) > 1e-9 * std::max(1.0, ticks))
    return PeriodProblem{"duration_s",
                         "must be a whole number (>= 1) of control.period_s (" + format_value(period_s) + " s)"};
  return std::nullopt;
}

}  // namespace trackbench
