#include "hil/board_emulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "controllers/controller.h"
#include "core/kinematics.h"

namespace trackbench::hil {

std::optional<BoardMode> parse_board_mode(const std::string& text) {
  if (text == "controller_on_board") return BoardMode::kControllerOnBoard;
  if (text == "plant_on_board") return BoardMode::kPlantOnBoard;
  return std::nullopt;
}

const char* to_string(BoardMode mode) {
  return mode == BoardMode::kControllerOnBoard ? "controller_on_board" : "plant_on_board";
}

MotorModelParams paper_motor_params() { return paper_motor_model(); }

std::string BoardSummary::line(BoardMode mode) const {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(2);
  o << "board-emu " << to_string(mode) << ": " << elapsed_s << " s, received "
    << link.packets_received << " (accepted " << link.packets_accepted << ", malformed "
    << link.malformed << ", wrong peer " << link.wrong_peer << ", lost " << link.lost
    << "), states " << states << ", commands in/out " << commands_received << "/" << commands_sent
    << ", encoders " << encoders_sent << ", heartbeats " << heartbeats_sent << ", arms " << arms
    << ", disarms " << disarms << ", sessions " << sessions << ", arms refused (busy) "
    << arms_refused_busy << ", sequence anomalies " << link.seq_anomalies
    << ", watchdog trips " << link.faults << (link.fault_latched ? " (latched)" : "")
    << "; injected: dropped " << injected.dropped << ", duplicated " << injected.duplicated
    << ", reordered " << injected.reordered << ", corrupted " << injected.corrupted
    << ", stalled " << injected.stalled << ", stopped " << injected.stopped;
  return o.str();
}

namespace {

using Clock = std::chrono::steady_clock;

std::unique_ptr<Controller> make_controller(const BoardEmulatorConfig& c) {
  const ControllerEntry* entry = find_controller(c.controller);
  if (entry == nullptr) {
    std::string known;
    for (const auto& e : controller_registry()) known += (known.empty() ? "" : ", ") + e.name;
    throw std::invalid_argument("board-emu: unknown controller '" + c.controller +
                                "' (known: " + known + ")");
  }
  const ParamSet params = c.controller_params ? *c.controller_params : defaults_of(entry->params);
  if (entry->check) {
    if (const std::string e = entry->check(params); !e.empty())
      throw std::invalid_argument("board-emu: controller " + c.controller + "." + e);
  }
  ControllerSetup setup;
  setup.geometry = c.geometry;
  setup.period_s = c.period_s;
  return entry->create(params, setup);
}

// Wheel angle [rad] -> cumulative encoder count, wrapping like a 32-bit hardware counter.
std::int32_t counts_of(double angle_rad, std::uint32_t counts_per_rev) {
  const double counts = std::floor(angle_rad / (2.0 * M_PI) * counts_per_rev);
  const auto wide = static_cast<std::int64_t>(std::fmod(counts, 4294967296.0));
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(wide));
}

}  // namespace

struct BoardEmulator::Impl {
  explicit Impl(const BoardEmulatorConfig& c)
      : config(c),
        socket(c.bind),
        supervisor(LinkConfig{c.peer, c.mode == BoardMode::kPlantOnBoard ? MessageType::kWheelCommand
                                                                       : MessageType::kState,
                              0.05}),
        left(c.motor),
        right(c.motor),
        pose(c.start_pose) {
    if (c.mode == BoardMode::kControllerOnBoard) controller = make_controller(c);
  }

  double now_s() const { return std::chrono::duration<double>(Clock::now() - epoch).count(); }
  Clock::time_point at(double t_s) const {
    return epoch + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t_s));
  }

  void send(const Payload& p) {
    ++sequence;
    const double t = now_s();
    const Datagram d = encode(sequence, t, p);
    supervisor.on_sent(sequence, t);
    if (injector) {
      injector->submit(d, t);
      flush(t);
    } else if (learned_peer()) {
      if (!socket.send_to(supervisor.config().peer, d.data(), d.size)) supervisor.on_send_failure();
    }
  }

  void flush(double t) {
    if (!injector) return;
    due.clear();
    injector->take_due(t, due);
    for (const auto& d : due)
      if (learned_peer() && !socket.send_to(supervisor.config().peer, d.data(), d.size))
        supervisor.on_send_failure();
  }

  bool learned_peer() const { return supervisor.config().peer.port != 0; }

  void log(const std::string& line) const {
    if (config.log) config.log(line);
  }

  // May `from` start a session? The configured address, and port unless that is 0 (any).
  bool may_start_session(const Endpoint& from) const {
    return from.address == config.peer.address && (config.peer.port == 0 || from.port == config.peer.port);
  }

  void start_session(const Endpoint& from, double t) {
    session_live = true;
    last_peer_traffic_s = t;
    ++summary.sessions;
    supervisor.set_peer(from);
    supervisor.forget_sequence();  // a new testbed counts from 1
    log("board-emu: session with " + to_string(from) + " started");
  }

  // DISARM, or silence: motors to zero, and the board is free for the next ARM. The peer is
  // kept until the next session starts, so an answer still held by the fault injector (the
  // DISARM's ACK behind a delay) reaches it.
  void end_session(const std::string& why) {
    if (!session_live) return;
    log("board-emu: session with " + to_string(supervisor.config().peer) + " ended: " + why);
    session_live = false;
    armed = false;
    watchdog_pending = false;
    command = WheelCommandMessage{};
    supervisor.disarm();
  }

  ArmState arm_state() const {
    if (!armed) return ArmState::kDisarmed;
    return supervisor.faulted() ? ArmState::kFaulted : ArmState::kArmed;
  }

  void handle(const UdpSocket::Received& r, const std::uint8_t* bytes) {
    const Decoded d = r.datagram_size > r.size ? oversized(r.datagram_size) : decode(bytes, r.size);
    const double t = now_s();
    const bool is_arm = d.ok() && d.message.header.type == MessageType::kArm;
    if (is_arm && !session_live && may_start_session(r.from)) start_session(r.from, t);
    // An ARM from the session's peer is heard whatever its sequence number: a testbed that
    // restarted on the same port counts from 1 again, and the ARM starts a new sequence.
    if (is_arm && session_live && r.from == supervisor.config().peer) supervisor.forget_sequence();
    if (is_arm && session_live && r.from != supervisor.config().peer) {
      // Silently: an ACK would tell the intruder nothing it may act on; its own arm times out.
      if (summary.arms_refused_busy++ < 10)
        log("board-emu: ARM from " + to_string(r.from) + " ignored: the session with " +
            to_string(supervisor.config().peer) + " is live");
    }
    if (supervisor.on_datagram(r.from, d, t) != LinkSupervisor::Verdict::kAccepted) return;
    if (session_live) last_peer_traffic_s = t;
    const Message& m = d.message;
    // The watchdog starts with the first command (plant_on_board) or state after the ARM, as the
    // testbed's does: until then the motors are at zero anyway.
    if (watchdog_pending && m.header.type == supervisor.config().feed) {
      watchdog_pending = false;
      supervisor.arm(t);
      log("board-emu: session with " + to_string(r.from) + " running: first " + to_string(m.header.type) +
          " after the ARM");
    }
    if (const auto* a = std::get_if<ArmMessage>(&m.payload)) {
      AckMessage ack{MessageType::kArm, m.header.sequence, a->token, AckResult::kAccepted};
      if (!(a->watchdog_timeout_s > 0.0 && a->watchdog_timeout_s <= 10.0)) {
        ack.result = AckResult::kRefusedBadTimeout;
      } else {
        ++summary.arms;
        supervisor.set_timeout_s(a->watchdog_timeout_s);
        supervisor.disarm();  // clears nothing yet: the first command starts the watchdog
        watchdog_pending = true;
        armed = true;
        reset_controller = true;
        command = WheelCommandMessage{};
        log("board-emu: session with " + to_string(r.from) + " armed");
      }
      send(ack);
    } else if (const auto* dis = std::get_if<DisarmMessage>(&m.payload)) {
      ++summary.disarms;
      send(AckMessage{MessageType::kDisarm, m.header.sequence, dis->token, AckResult::kAccepted});
      end_session("DISARM");
    } else if (const auto* s = std::get_if<StateMessage>(&m.payload)) {
      ++summary.states;
      if (config.mode == BoardMode::kControllerOnBoard && armed) answer_state(*s, m.header.sequence);
    } else if (const auto* c = std::get_if<WheelCommandMessage>(&m.payload)) {
      ++summary.commands_received;
      if (config.mode == BoardMode::kPlantOnBoard && armed && !supervisor.faulted()) {
        command = *c;
        applied_sequence = m.header.sequence;
        if (config.lockstep) step_plant(now_s());
      }
    }
  }

  void answer_state(const StateMessage& s, std::uint32_t state_sequence) {
    Observation obs;
    obs.t = s.t_s;
    obs.pose = s.pose;
    obs.wheel_speeds = s.measured;
    obs.reference.t = s.t_s;
    obs.reference.pose = s.reference;
    obs.reference.twist = s.reference_twist;
    // STATE carries no preview: a controller on the board sees the reference at t only.
    obs.preview = obs.reference;
    if (reset_controller) {
      controller->reset(obs);
      reset_controller = false;
    }
    const Command c = controller->step(obs);
    const WheelSpeeds w =
        c.kind == Command::Kind::kTwist ? inverse_kinematics(config.geometry, c.twist) : c.wheels;
    ++summary.commands_sent;
    send(WheelCommandMessage{state_sequence, CommandKind::kWheelSpeeds, w.left, w.right});
  }

  // One period of the robot: the wheel speeds y(k) = C x(k) drive the kinematics over Ts, then
  // the motors advance with this period's input (the last command, or zero in a safe stop).
  void step_plant(double t) {
    const bool stop = !armed || supervisor.update(t);
    const double ul = stop ? 0.0 : command.left;
    const double ur = stop ? 0.0 : command.right;
    const WheelSpeeds speeds{left.output(ul), right.output(ur)};
    const double dt = config.motor.Ts_s;
    pose = integrate_unicycle(pose, forward_kinematics(config.geometry, speeds), dt);
    left_angle += speeds.left * dt;
    right_angle += speeds.right * dt;
    left.advance(ul);
    right.advance(ur);

    EncoderMessage e;
    e.ack_sequence = applied_sequence;
    e.counts_per_rev = config.counts_per_rev;
    e.left_counts = counts_of(left_angle, config.counts_per_rev);
    e.right_counts = counts_of(right_angle, config.counts_per_rev);
    e.speeds = speeds;
    const double none = std::numeric_limits<double>::quiet_NaN();
    e.odometry = config.odometry ? pose : Pose2{none, none, none};
    ++summary.encoders_sent;
    send(e);
  }

  BoardEmulatorConfig config;
  UdpSocket socket;
  LinkSupervisor supervisor;
  std::unique_ptr<Controller> controller;
  std::unique_ptr<FaultInjector> injector;
  std::vector<Datagram> due;
  MotorModel left, right;
  Pose2 pose;
  double left_angle = 0.0, right_angle = 0.0;
  WheelCommandMessage command;
  std::uint32_t applied_sequence = 0;
  std::uint32_t sequence = 0;
  bool armed = false;
  bool watchdog_pending = false;  // ARMed: the first feed datagram starts the watchdog
  bool session_live = false;
  double last_peer_traffic_s = 0.0;
  bool reset_controller = true;
  Clock::time_point epoch = Clock::now();
  BoardSummary summary;
};

BoardEmulator::BoardEmulator(BoardEmulatorConfig config) : config_(std::move(config)) {
  if (config_.mode == BoardMode::kPlantOnBoard) {
    if (const std::string e = config_.motor.check(); !e.empty())
      throw std::invalid_argument("board-emu: motor model: " + e);
  }
  if (!(config_.period_s > 0.0)) throw std::invalid_argument("board-emu: period_s must be > 0");
  impl_ = std::make_unique<Impl>(config_);
}

BoardEmulator::~BoardEmulator() = default;

Endpoint BoardEmulator::local_endpoint() const { return impl_->socket.local_endpoint(); }

BoardSummary BoardEmulator::run() {
  Impl& s = *impl_;
  s.epoch = Clock::now();
  if (config_.faults.any())
    s.injector = std::make_unique<FaultInjector>(config_.faults, config_.seed, 0.0);
  const double end_s = config_.duration_s;
  double next_heartbeat_s = 0.0;
  double next_step_s = config_.period_s;
  std::array<std::uint8_t, 256> buffer{};
  const bool plant = config_.mode == BoardMode::kPlantOnBoard;

  // Bounded by duration_s and by stop_; every wait below ends within 20 ms.
  while (!stop_.load() && s.now_s() < end_s) {
    double wake_s = std::min({end_s, s.now_s() + 0.02, next_heartbeat_s});
    if (s.injector) wake_s = std::min(wake_s, s.injector->next_release_s());
    if (plant && !config_.lockstep) wake_s = std::min(wake_s, next_step_s);
    const auto r = s.socket.receive_until(buffer.data(), buffer.size(), s.at(wake_s));
    if (r.status == UdpSocket::Status::kDatagram) s.handle(r, buffer.data());
    const double t = s.now_s();
    if (s.session_live && t - s.last_peer_traffic_s > config_.session_timeout_s) {
      std::ostringstream why;
      why << "no valid datagram for " << config_.session_timeout_s << " s";
      s.end_session(why.str());
    }
    s.flush(t);
    if (t >= next_heartbeat_s) {
      ++s.summary.heartbeats_sent;
      s.send(HeartbeatMessage{s.arm_state(), s.supervisor.faulted() ? 1u : 0u});
      next_heartbeat_s += config_.heartbeat_period_s;
      if (next_heartbeat_s < t) next_heartbeat_s = t + config_.heartbeat_period_s;
    }
    if (plant && !config_.lockstep && t >= next_step_s) {
      s.step_plant(t);
      next_step_s += config_.period_s;
      // A board that fell behind by more than a period skips the lost steps (and says so in
      // the summary's elapsed time); a real board's loop would overrun the same way.
      if (next_step_s < t) next_step_s = t + config_.period_s;
    }
  }
  s.summary.elapsed_s = s.now_s();
  s.summary.link = s.supervisor.stats();
  if (s.injector) s.summary.injected = s.injector->counts();
  return s.summary;
}

}  // namespace trackbench::hil
