#include <gtest/gtest.h>

#include "controllers/open_loop.h"

namespace trackbench {
namespace {

TEST(OpenLoop, HoldsEachRowUntilTheNext) {
  OpenLoopParams p;
  p.schedule = {{0.0, 1.0, 2.0}, {5.0, -1.0, 0.5}};
  EXPECT_EQ(open_loop_value(p, 0.0), std::make_pair(1.0, 2.0));
  EXPECT_EQ(open_loop_value(p, 4.99), std::make_pair(1.0, 2.0));
  EXPECT_EQ(open_loop_value(p, 5.0), std::make_pair(-1.0, 0.5));
}

TEST(OpenLoop, RampsLinearlyFromRestAndBetweenRows) {
  OpenLoopParams p;
  p.schedule = {{0.0, 4.0, -4.0}, {10.0, 0.0, 0.0}};
  p.ramp_s = 2.0;
  // Half-way through the first ramp: half of (4, -4).
  auto v = open_loop_value(p, 1.0);
  EXPECT_DOUBLE_EQ(v.first, 2.0);
  EXPECT_DOUBLE_EQ(v.second, -2.0);
  EXPECT_DOUBLE_EQ(open_loop_value(p, 3.0).first, 4.0);
  // 0.5 s into the ramp down from 4 to 0: 3.
  EXPECT_DOUBLE_EQ(open_loop_value(p, 10.5).first, 3.0);
}

TEST(OpenLoop, EntryRejectsAScheduleThatGoesBackInTime) {
  const ControllerEntry e = open_loop_entry();
  ParamSet p = defaults_of(e.params);
  p.set("schedule", NumberMatrix{{0.0, 1.0, 1.0}, {0.0, 2.0, 2.0}});
  EXPECT_EQ(e.check(p), "schedule: row 1 starts no later than the row before it");
}

TEST(OpenLoop, WheelModeCommandsWheelSpeeds) {
  const ControllerEntry e = open_loop_entry();
  ParamSet p = defaults_of(e.params);
  p.set("mode", std::string("wheel_speeds"));
  p.set("schedule", NumberMatrix{{0.0, 5.0, -5.0}});
  auto c = e.create(p, ControllerSetup{});
  Observation obs;
  obs.t = 1.0;
  const Command cmd = c->step(obs);
  EXPECT_EQ(cmd.kind, Command::Kind::kWheelSpeeds);
  EXPECT_EQ(cmd.wheels.left, 5.0);
  EXPECT_EQ(cmd.wheels.right, -5.0);
}

}  // namespace
}  // namespace trackbench
