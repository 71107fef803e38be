#include "controllers/wheel_loops.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "kinematic_sim.h"

namespace trackbench {
namespace {

struct StepResponse {
  double final_speed = 0.0;  // [rad/s] after the run
  double peak_speed = 0.0;
  double max_abs_u = 0.0;
};

// One wheel: the loop drives the paper motor towards `desired` for `duration_s` at 10 ms.
StepResponse step_response(const std::string& loop_name, double desired, double duration_s,
                           ParamSet params = {}) {
  const WheelLoopEntry* entry = find_wheel_loop(loop_name);
  EXPECT_NE(entry, nullptr);
  const MotorModelParams motor = testing::paper_motor();
  if (params.values().empty()) params = defaults_of(entry->params);
  auto loop = entry->create(params, WheelLoopSetup{motor, 0.01});
  MotorModel m(motor);
  StepResponse out;
  for (int k = 0; k < static_cast<int>(duration_s / 0.01); ++k) {
    const double u = loop->step({desired, m.state_output(), m.state()});
    out.max_abs_u = std::max(out.max_abs_u, std::abs(u));
    m.advance(u);
    out.peak_speed = std::max(out.peak_speed, m.state_output());
  }
  out.final_speed = m.state_output();
  return out;
}

TEST(WheelLoops, EveryRegisteredLoopIsCreatedWithItsDefaults) {
  for (const char* name : {"none", "lqr_servo", "pi"}) EXPECT_NE(find_wheel_loop(name), nullptr) << name;
}

TEST(WheelLoops, LqrServoReachesAStepWithoutSteadyStateError) {
  // Closed-loop poles |z| <= 0.924 (time constant 0.13 s): 5 s is ~40 time constants.
  EXPECT_NEAR(step_response("lqr_servo", 1.0, 5.0).final_speed, 1.0, 1e-6);
}

TEST(WheelLoops, PiReachesAStepWithoutSteadyStateError) {
  // Slowest pole |z| = 0.911 (time constant 0.11 s).
  EXPECT_NEAR(step_response("pi", 1.0, 5.0).final_speed, 1.0, 1e-6);
}

TEST(WheelLoops, LoopsOvershootLessThanTheBareMotor) {
  // The bare motor (loop none) overshoots 80 % on a step (paper-notes); both loops are designed to
  // damp it.
  const double bare = step_response("none", 1.0, 2.0).peak_speed;
  EXPECT_GT(bare, 1.7);
  EXPECT_LT(step_response("lqr_servo", 1.0, 2.0).peak_speed, 1.2);
  EXPECT_LT(step_response("pi", 1.0, 2.0).peak_speed, 1.2);
}

TEST(WheelLoops, ClampTheMotorInputAndRecoverWithoutWindup) {
  for (const char* name : {"lqr_servo", "pi"}) {
    SCOPED_TRACE(name);
    const WheelLoopEntry* entry = find_wheel_loop(name);
    ParamSet params = defaults_of(entry->params);
    params.set("u_limit", 2.0);
    const MotorModelParams motor = testing::paper_motor();
    auto loop = entry->create(params, WheelLoopSetup{motor, 0.01});
    MotorModel m(motor);
    // 10 s asking for 5 rad/s, which the 2 rad/s limit cannot give: u sits at the limit.
    double u = 0.0;
    for (int k = 0; k < 1000; ++k) {
      u = loop->step({5.0, m.state_output(), m.state()});
      ASSERT_LE(std::abs(u), 2.0);
      m.advance(u);
    }
    EXPECT_NEAR(u, 2.0, 1e-9);
    // Then ask for 1 rad/s: with an integrator wound up over 10 s the input would stay at the limit
    // for seconds; with conditional integration the speed is within 5 % of 1 rad/s after 2 s.
    for (int k = 0; k < 200; ++k) m.advance(loop->step({1.0, m.state_output(), m.state()}));
    EXPECT_NEAR(m.state_output(), 1.0, 0.05);
  }
}

}  // namespace
}  // namespace trackbench
