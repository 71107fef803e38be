#include "controllers/open_loop.h"

#include <gtest/gtest.h>

namespace trackbench {
namespace {

TEST(OpenLoop, RampsLinearlyFromOneRowToTheNext) {
  OpenLoopParams p;
  p.schedule = {{0.0, 0.0, 0.0}, {1.0, 1.0, 2.0}};
  p.ramp_s = 0.5;
  // Half-way through the ramp that starts at t = 1: (0 + 0.5 (1 - 0), 0 + 0.5 (2 - 0)).
  const auto [a, b] = open_loop_value(p, 1.25);
  EXPECT_NEAR(a, 0.5, 1e-12);
  EXPECT_NEAR(b, 1.0, 1e-12);
}

TEST(OpenLoop, RejectsAScheduleThatGoesBackInTime) {
  const ControllerEntry e = open_loop_entry();
  ParamSet p = defaults_of(e.params);
  p.set("schedule", NumberMatrix{{0.0, 0.0, 0.0}, {2.0, 0.1, 0.0}, {1.0, 0.0, 0.0}});
  EXPECT_EQ(e.check(p), "schedule: row 2 starts no later than the row before it");
}

}  // namespace
}  // namespace trackbench
