#pragma once

#include "sim/scenario.h"

namespace trackbench {
// Prints steps/s, ticks/s and real-time factor of the bare Bullet loop and of the testbed with
// and without logging, best of `repeats`, and the ratios. Returns the exit code.
int run_bench(const Scenario& scenario, int repeats);
}  // namespace trackbench
