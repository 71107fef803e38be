#pragma once

#include <string>
#include <vector>

#include "sim/scenario.h"

namespace trackbench {
// Runs every run of the given scenario files (a file's compare: list, or its one run), `jobs` at
// a time, into out_dir/<name>/, and writes comparison.csv, comparison.md and comparison.json.
// Returns the exit code.
//
// With a sweep (`--sweep reference.period_s=100,200,400`) every run the key reaches is repeated for
// each value, named <run>@<value>, and sweep.csv lists the metrics against the value. A key
// addressed to one run (`--sweep polar.controller.k_rho=0.1,0.4`) repeats that run only.
struct Sweep {
  std::string key;                  // empty: no sweep
  std::vector<std::string> values;  // YAML scalars
};
Sweep parse_sweep(const std::string& text);  // "key=v1,v2,..."; throws ConfigError

int run_compare(const std::vector<std::string>& scenario_paths, const std::vector<Override>& overrides,
                const std::string& out_dir, int jobs, bool quiet, const Sweep& sweep = {});
}  // namespace trackbench
