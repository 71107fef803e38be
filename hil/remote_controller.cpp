#include "hil/remote_controller.h"

namespace trackbench::hil {

StateMessage state_of(const Observation& obs) {
  StateMessage s;
  s.t_s = obs.t;
  s.pose = obs.pose;
  s.reference = obs.reference.pose;
  s.reference_twist = obs.reference.twist;
  s.measured = obs.wheel_speeds;
  return s;
}

Command RemoteController::step(const Observation& obs) {
  last_ = bridge_.exchange(state_of(obs));
  if (last_.safe_stop) return Command::from_wheels({0.0, 0.0});
  if (last_.command.kind != CommandKind::kWheelSpeeds) {
    ++wrong_kind_;
    return Command::from_wheels({0.0, 0.0});
  }
  return Command::from_wheels({last_.command.left, last_.command.right});
}

}  // namespace trackbench::hil
