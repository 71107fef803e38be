// Each tracking controller on a figure eight and a straight line, on the real physics
// (scenarios/figure_eight.yaml, scenarios/line.yaml), each with the lqr_servo inner loop. The
// error is taken once the start offset has been absorbed (after t_settle). Bounds: the polar law
// has no feedforward and lags by about v_r / k_rho (5 % margin on the peak reference speed);
// the others were measured at 1.5-3x below their bound (kanayama 2.5 mm and 0 mm, pure_pursuit
// 11 mm and 0.4 mm, lqr_tracking 37 mm and 75 mm: its Q = 0.98 I, R = 30.2 I design is slow,
// closed-loop poles at |z| = 0.998, a 5 s time constant).
#include <gtest/gtest.h>

#include <algorithm>

#include "sim/scenario.h"
#include "sim/simulation.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

struct Case {
  const char* scenario;
  const char* controller;
  double t_settle_s;
  double bound_m;  // < 0: the polar lag bound, 1.05 * max v_r / k_rho
};

double settled_max_error(const Case& c, double* max_v_ref) {
  const Scenario sc = load_scenario(trackbench::testing::source_dir() + "/scenarios/" + c.scenario,
                                    {}, c.controller);  // the compare entry of that name
  Simulation sim(sc);
  double worst = 0.0;
  *max_v_ref = 0.0;
  while (!sim.done()) {
    const TickRecord r = sim.tick();
    *max_v_ref = std::max(*max_v_ref, r.reference.twist.v);
    if (r.t > c.t_settle_s) worst = std::max(worst, r.error.norm);
  }
  return worst;
}

// Readable test output instead of gtest's byte dump.
void PrintTo(const Case& c, std::ostream* os) { *os << c.controller << " on " << c.scenario; }

class ControllersOnPhysics : public ::testing::TestWithParam<Case> {};

TEST_P(ControllersOnPhysics, TracksWithinItsBound) {
  const Case c = GetParam();
  double v_max = 0.0;
  const double err = settled_max_error(c, &v_max);
  const double bound = c.bound_m > 0 ? c.bound_m : 1.05 * v_max / 0.2;
  EXPECT_LT(err, bound) << c.controller << " on " << c.scenario;
}

INSTANTIATE_TEST_SUITE_P(
    FigureEightAndLine, ControllersOnPhysics,
    ::testing::Values(Case{"figure_eight.yaml", "polar", 20.0, -1.0}, Case{"figure_eight.yaml", "lqr_tracking", 20.0, 0.06},
                      Case{"figure_eight.yaml", "kanayama", 20.0, 0.01}, Case{"figure_eight.yaml", "pure_pursuit", 20.0, 0.025},
                      Case{"line.yaml", "polar", 10.0, -1.0}, Case{"line.yaml", "lqr_tracking", 10.0, 0.10},
                      Case{"line.yaml", "kanayama", 10.0, 0.01}, Case{"line.yaml", "pure_pursuit", 10.0, 0.01}),
    [](const ::testing::TestParamInfo<Case>& param_info) {
      const std::string file = param_info.param.scenario;
      return file.substr(0, file.find('.')) + "_" + param_info.param.controller;
    });

}  // namespace
}  // namespace trackbench
