// The controller of a controller_on_board run: the board's. Each step sends the observation to
// the board as a STATE and returns the WHEEL_COMMAND it answers, through BoardBridge::exchange
// (which also paces the tick). To the loop it is one more trackbench::Controller, so the tick
// reads the same whether the controller runs here or on the board.
#pragma once

#include <cstdint>

#include "controllers/controller.h"
#include "hil/bridge.h"

namespace trackbench::hil {

// The Observation -> STATE mapping (docs/hil-protocol.md, STATE). The preview is not sent: a
// controller on the board sees the reference at t only.
StateMessage state_of(const Observation& obs);

class RemoteController final : public Controller {
 public:
  // `bridge` must be armed before the first step and outlive this object.
  explicit RemoteController(BoardBridge& bridge) : bridge_(bridge) {}

  // The board resets its own controller on the first STATE after an ARM; nothing to do here.
  void reset(const Observation& first) override { (void)first; }
  // Wheel speeds from the board; zero when the watchdog has stopped the wheels (safe stop), and
  // zero for a command of the wrong kind (motor inputs are no wheel speeds: never guess).
  Command step(const Observation& obs) override;

  // What the last step saw of the link, for the record.
  const ControllerTick& last_tick() const { return last_; }
  // Commands of kind motor_inputs received, each answered with a zero command.
  std::uint64_t wrong_kind_commands() const { return wrong_kind_; }

 private:
  BoardBridge& bridge_;
  ControllerTick last_;
  std::uint64_t wrong_kind_ = 0;
};

}  // namespace trackbench::hil
