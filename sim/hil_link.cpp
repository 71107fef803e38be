#include "sim/hil_link.h"

#include <iostream>
#include <sstream>

namespace trackbench {

HilLink::HilLink(const Scenario& scenario, bool quiet)
    : scenario_(scenario), mode_(*hil::parse_hil_mode(scenario.hil.string("mode"))), quiet_(quiet) {}

bool HilLink::on() const { return mode_ != hil::HilMode::kOff; }

std::string HilLink::open() {
  if (!on()) return "";
  try {
    hil::BridgeConfig config = hil::bridge_config(scenario_.hil, scenario_.period_s);
    config.log_missed_deadlines = !quiet_;
    bridge_ = std::make_unique<hil::BoardBridge>(config);
  } catch (const std::exception& e) {
    return std::string("hil: ") + e.what();
  }
  if (mode_ == hil::HilMode::kControllerOnBoard) {
    controller_ = std::make_unique<hil::RemoteController>(*bridge_);
    remote_controller_ = controller_.get();
  } else {
    // Until its first reading it measures the initial pose at rest, which is also what that
    // reading is placed at (see RemotePlant).
    plant_ = std::make_unique<hil::RemotePlant>(*bridge_, scenario_.wheels.geometry, scenario_.period_s,
                                                scenario_.initial_pose);
    remote_plant_ = plant_.get();
  }
  return "";
}

std::string HilLink::arm() {
  if (!bridge_) return "";
  if (!quiet_ && !bridge_->config().key)
    std::cerr << "hil: warning: hil.key_file is none: the session is not authenticated, and a board "
                 "without a key can be taken over by any process that reaches its port\n";
  if (const auto armed = bridge_->arm(); !armed.ok) return armed.message;
  if (remote_plant_) {
    if (!remote_plant_->wait_first_reading())
      return "hil: no ENCODER reading from board " + hil::to_string(bridge_->config().board) + " within " +
             number_to_text(bridge_->config().timeout_s) + " s of arming; wheels held at zero";
  }
  return "";
}

std::unique_ptr<Controller> HilLink::take_controller() { return std::move(controller_); }

std::unique_ptr<Plant> HilLink::take_plant() { return std::move(plant_); }

void HilLink::annotate(TickRecord& rec) {
  if (remote_controller_ && remote_controller_->last_tick().safe_stop) rec.link_fault = true;
  if (remote_plant_ && remote_plant_->last_tick().safe_stop) {
    rec.link_fault = true;
    rec.wheels_cmd = {};
    rec.twist_cmd = {};
    rec.u = {};
  }
  if (!rec.has_pose) ++ticks_without_pose_;
}

bool HilLink::fault_latched() const { return bridge_ && bridge_->fault_latched(); }

std::string HilLink::fault_message(double t_s) const {
  const hil::LinkStats s = bridge_->stats();
  std::ostringstream o;
  o << "hil: watchdog: no valid "
    << (mode_ == hil::HilMode::kControllerOnBoard ? "WHEEL_COMMAND" : "ENCODER") << " from board "
    << hil::to_string(bridge_->config().board) << " for " << bridge_->config().timeout_s << " s; wheels stopped at t = "
    << t_s << " s, " << s.last_stop_latency_s * 1e3 << " ms after the last valid packet (latched until re-armed)";
  if (!bridge_->last_problem().empty()) o << "; last problem: " << bridge_->last_problem();
  return o.str();
}

void HilLink::finish() {
  if (bridge_) bridge_->disarm();
}

std::vector<std::pair<std::string, std::string>> HilLink::strings() const {
  if (!on()) return {};
  return {{"hil_mode", hil::to_string(mode_)}};
}

MetricList HilLink::metrics() const {
  if (!bridge_) return {};
  const hil::LinkStats s = bridge_->stats();
  MetricList m = hil::flat_metrics(s);
  // Loss as a share of what the board sent us (gaps in its sequence numbers).
  const double expected = static_cast<double>(s.packets_accepted + s.lost);
  m.emplace_back("hil_loss_pct", expected > 0 ? 100.0 * static_cast<double>(s.lost) / expected : 0.0);
  m.emplace_back("hil_ticks_without_pose", static_cast<double>(ticks_without_pose_));
  if (remote_controller_)
    m.emplace_back("hil_wrong_kind_commands", static_cast<double>(remote_controller_->wrong_kind_commands()));
  return m;
}

}  // namespace trackbench
