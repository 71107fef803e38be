// Inner wheel-speed loops (one instance per wheel).
#pragma once

#include "controllers/controller.h"

namespace trackbench {

// none: the desired wheel speed goes straight into the motor model as its input.
WheelLoopEntry no_wheel_loop_entry();

}  // namespace trackbench
