// What duration_s and control.period_s must satisfy for a run to be the run it says it is: at
// least one control tick, a whole number of them, and not so many that the count means nothing.
// The physics step is control.period_s / physics.substeps, always shorter than the period, so
// the period needs no check against it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace trackbench {

// The most control ticks one run may take. scenarios/default.yaml (6,000 ticks, 10 substeps)
// runs in 2 s with its log and writes 433 bytes of trajectory.csv a tick: 1e9 ticks would be
// about four days of CPU and 430 GB. A run of 86,400 s (the longest duration_s) at a 1 ms
// period takes 8.64e7. The bound also keeps the count far inside int64: a 1e-30 s period asked
// for 6e31 ticks, Scenario::ticks() could not hold it, and the run "completed" with none.
inline constexpr double kMaxControlTicks = 1e9;

// The key at fault and why, or nothing when the pair is fine.
struct PeriodProblem {
  std::string key;  // "control.period_s" or "duration_s"
  std::string what;
};
std::optional<PeriodProblem> check_control_period(double duration_s, double period_s);

}  // namespace trackbench
