#include "controllers/wheel_loops.h"

namespace trackbench {

namespace {
class PassThrough final : public WheelSpeedLoop {
 public:
  double step(const WheelLoopInput& in) override { return in.desired_radps; }
};
}  // namespace

WheelLoopEntry no_wheel_loop_entry() {
  WheelLoopEntry e;
  e.name = "none";
  e.summary = "desired wheel speed is the motor input (the motor model has unit DC gain)";
  e.create = [](const ParamSet&, const WheelLoopSetup&) { return std::make_unique<PassThrough>(); };
  return e;
}

}  // namespace trackbench
