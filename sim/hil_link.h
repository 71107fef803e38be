// The hardware-in-the-loop side of a run (hil.mode not off), used by run_scenario().
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hil/bridge.h"
#include "hil/remote_controller.h"
#include "hil/remote_plant.h"
#include "sim/metrics.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

namespace trackbench {

// The hardware-in-the-loop side of a run (hil.mode not off). It owns the bridge the remote
// controller or remote plant talk through, so it is declared before the Simulation that holds
// them and outlives it. open() makes the (unarmed) remote objects the Simulation is built with;
// arm() goes right before the first tick, so nothing slow (building the world, the first frame)
// stands between the board's ACK and the first exchange; finish() disarms after the last tick.
// The bridge's exchange paces every tick, so nothing here sleeps.
class HilLink {
 public:
  // `quiet`: no line on stderr per missed deadline (they are still counted in the metrics).
  HilLink(const Scenario& scenario, bool quiet);
  bool on() const;

  // Binds the socket and makes the remote controller or plant, unarmed. "" or why not.
  std::string open();
  // Arms the board and (plant_on_board) reads the robot's first measurement. "" or why not.
  std::string arm();
  std::unique_ptr<Controller> take_controller();
  std::unique_ptr<Plant> take_plant();

  // The link's view of the tick just run. In plant_on_board a safe stop means the board was sent
  // zero, whatever the loop computed: the record shows what the robot got.
  void annotate(TickRecord& rec);
  bool fault_latched() const;
  std::string fault_message(double t_s) const;
  void finish();

  std::vector<std::pair<std::string, std::string>> strings() const;
  MetricList metrics() const;

 private:
  const Scenario& scenario_;
  hil::HilMode mode_;
  bool quiet_;
  std::unique_ptr<hil::BoardBridge> bridge_;
  std::unique_ptr<hil::RemoteController> controller_;  // until the Simulation takes it
  std::unique_ptr<hil::RemotePlant> plant_;
  const hil::RemoteController* remote_controller_ = nullptr;  // owned by the Simulation
  hil::RemotePlant* remote_plant_ = nullptr;
  std::int64_t ticks_without_pose_ = 0;
};

}  // namespace trackbench
