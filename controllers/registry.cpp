// The one list of every controller and inner loop that a scenario can name.
#include "controllers/controller.h"
#include "controllers/kanayama.h"
#include "controllers/lqr_tracking.h"
#include "controllers/open_loop.h"
#include "controllers/polar.h"
#include "controllers/pure_pursuit.h"
#include "controllers/wheel_loops.h"

namespace trackbench {

const std::vector<ControllerEntry>& controller_registry() {
  static const std::vector<ControllerEntry> registry = {
      open_loop_entry(),
      polar_entry(),
      lqr_tracking_entry(),
      kanayama_entry(),
      pure_pursuit_entry(),
  };
  return registry;
}

const ControllerEntry* find_controller(const std::string& name) {
  for (const auto& e : controller_registry())
    if (e.name == name) return &e;
  return nullptr;
}

const std::vector<WheelLoopEntry>& wheel_loop_registry() {
  static const std::vector<WheelLoopEntry> registry = {
      no_wheel_loop_entry(),
      lqr_servo_wheel_loop_entry(),
      pi_wheel_loop_entry(),
  };
  return registry;
}

const WheelLoopEntry* find_wheel_loop(const std::string& name) {
  for (const auto& e : wheel_loop_registry())
    if (e.name == name) return &e;
  return nullptr;
}

}  // namespace trackbench
