#include "hil/board_emulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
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
    << arms_refused_busy << ", hellos " << hellos << ", busy answers " << busy_answers
    << ", arms refused (not authenticated) " << arms_refused_unauthenticated << ", unauthenticated "
    << link.unauthenticated << ", commands dropped on receipt " << commands_dropped
    << ", sequence anomalies " << link.seq_anomalies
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
    const Datagram d = encode(sequence, t, p, session_key ? &*session_key : nullptr);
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

  // An answer to someone who is not (yet) the session's peer: CHALLENGE, BUSY, a refusal.
  // Untagged, past the fault injector. To a stranger while a session is live it is numbered on
  // a counter of its own, so the session's testbed sees no gap in the board's numbering.
  void send_direct(const Endpoint& to, const Payload& p) {
    const std::uint32_t seq = session_live && to != supervisor.config().peer ? ++outside_sequence : ++sequence;
    const Datagram d = encode(seq, now_s(), p);
    socket.send_to(to, d.data(), d.size);
  }

  void answer_busy(const Endpoint& from, std::uint32_t token, const char* what) {
    const Endpoint peer = supervisor.config().peer;
    ++summary.busy_answers;
    send_direct(from, BusyMessage{token, peer.address, peer.port});
    if (summary.busy_answers <= 10)
      log(std::string("board-emu: ") + what + " from " + to_string(from) + " ignored (answered BUSY): the session with " +
          to_string(peer) + " is live");
  }

  // The CHALLENGE this board sent `from` (the newest one), if any; handshakes older than 5 s
  // are forgotten.
  struct Challenge {
    Endpoint from;
    Nonce testbed{}, board{};
    double time_s = -1.0;
  };
  Challenge* challenge_for(const Endpoint& from, double t) {
    for (auto& c : challenges)
      if (c.time_s >= 0.0 && c.from == from && t - c.time_s <= 5.0) return &c;
    return nullptr;
  }
  void remember_challenge(const Challenge& c) {
    // At most 8 handshakes in flight: a new one replaces the one for the same sender, else the
    // oldest (a flood of HELLOs can delay a testbed's handshake, never forge one).
    Challenge* slot = nullptr;
    for (auto& x : challenges)
      if (x.from == c.from) slot = &x;
    if (slot == nullptr) {
      slot = &challenges[0];
      for (auto& x : challenges)
        if (x.time_s < slot->time_s) slot = &x;
    }
    *slot = c;
  }

  void log(const std::string& line) const {
    if (config.log) config.log(line);
  }

  // May `from` start a session? The configured address, and port unless that is 0 (any).
  bool may_start_session(const Endpoint& from) const {
    return from.address == config.peer.address && (config.peer.port == 0 || from.port == config.peer.port);
  }

  // A new session, or the live one's testbed re-arming (with a new handshake, so a new key).
  void start_session(const Endpoint& from, double t, const std::optional<SessionKey>& key) {
    const bool rearm = session_live && from == supervisor.config().peer;
    session_live = true;
    last_peer_traffic_s = t;
    session_key = key;
    received_feed = 0;
    supervisor.set_peer(from);
    supervisor.forget_sequence();  // a new testbed counts from 1
    if (rearm) return;
    ++summary.sessions;
    outside_sequence = 0;
    log("board-emu: session with " + to_string(from) + " started" + (key ? " (authenticated)" : " (no key)"));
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
    session_key.reset();
  }

  ArmState arm_state() const {
    if (!armed) return ArmState::kDisarmed;
    return supervisor.faulted() ? ArmState::kFaulted : ArmState::kArmed;
  }

  void handle(const UdpSocket::Received& r, const std::uint8_t* bytes) {
    const Decoded d = r.datagram_size > r.size ? oversized(r.datagram_size) : decode(bytes, r.size);
    const double t = now_s();
    const Endpoint& peer = supervisor.config().peer;
    const bool from_peer = session_live && r.from == peer;
    // A testbed of another protocol version gets one answer in this board's version, so it can
    // say "the peer speaks version 2" in one line instead of timing out.
    if (d.status == DecodeStatus::kBadVersion && !session_live && may_start_session(r.from)) {
      if (version_answers++ < 10)
        log("board-emu: " + to_string(r.from) + " speaks trackbench HIL protocol version " +
            std::to_string(d.peer_version) + ", this board speaks version " + std::to_string(kProtocolVersion) +
            ": refused");
      send_direct(r.from, HeartbeatMessage{ArmState::kDisarmed, 0});
      return;
    }
    const MessageType type = d.ok() ? d.message.header.type : MessageType::kHeartbeat;
    if (d.ok() && type == MessageType::kHello) {
      const auto& h = std::get<HelloMessage>(d.message.payload);
      if (session_live && !from_peer) return answer_busy(r.from, h.token, "HELLO");
      if (!may_start_session(r.from)) return;
      ++summary.hellos;
      // A resent HELLO (its CHALLENGE was lost or late) gets the same nonce again, so whichever
      // CHALLENGE the testbed takes, its ARM matches.
      Challenge* pending = challenge_for(r.from, t);
      Challenge c = pending != nullptr && pending->testbed == h.nonce ? *pending
                                                                    : Challenge{r.from, h.nonce, random_nonce(), t};
      remember_challenge(c);
      send_direct(r.from, ChallengeMessage{h.token, config.key ? kChallengeKeyRequired : 0u, c.board});
      return;
    }
    if (d.ok() && type == MessageType::kArm) {
      const auto& a = std::get<ArmMessage>(d.message.payload);
      if (session_live && !from_peer) {
        ++summary.arms_refused_busy;
        return answer_busy(r.from, a.token, "ARM");
      }
      if (!may_start_session(r.from)) return;
      Challenge* c = challenge_for(r.from, t);
      std::optional<SessionKey> key;
      if (c != nullptr && config.key) key = derive_session_key(*config.key, c->testbed, c->board);
      // No CHALLENGE pending but the sender is the live session's testbed: an ARM resent because
      // the ACK was lost, checked under the session's key below like any of its datagrams.
      const bool resent = c == nullptr && from_peer;
      if (!resent && (c == nullptr || (key && !verify_datagram_tag(*key, bytes, r.size)))) {
        ++summary.arms_refused_unauthenticated;
        if (summary.arms_refused_unauthenticated <= 10)
          log("board-emu: ARM from " + to_string(r.from) + " refused: " +
              (c == nullptr ? "no HELLO before it" : "its tag does not match the session key (wrong or no key)"));
        send_direct(r.from, AckMessage{MessageType::kArm, d.message.header.sequence, a.token,
                                       AckResult::kRefusedNotAuthenticated, 0});
        return;
      }
      if (!resent) {
        c->time_s = -1.0;  // one ARM per CHALLENGE: a replayed ARM finds none
        start_session(r.from, t, key);
      }
    }
    // The injected receive-side loss: the session's commands (or states) only, never its
    // handshake, so a run still arms and disarms.
    if (d.ok() && from_peer && armed && type == supervisor.config().feed && drop_commands &&
        drop_draw(rng) < config.drop_commands_fraction) {
      ++summary.commands_dropped;
      return;
    }
    const bool authentic = !session_key || !d.ok() || r.from != peer || !needs_tag(d.message) ||
                           verify_datagram_tag(*session_key, bytes, r.size);
    if (!authentic && unauthenticated_logged++ < 10)
      log("board-emu: a " + std::string(to_string(type)) + " from " + to_string(r.from) +
          " with a wrong session tag: dropped");
    if (supervisor.on_datagram(r.from, d, t, authentic) != LinkSupervisor::Verdict::kAccepted) return;
    if (session_live) last_peer_traffic_s = t;
    const Message& m = d.message;
    if (m.header.type == supervisor.config().feed) ++received_feed;
    // The watchdog starts with the first command (plant_on_board) or state after the ARM, as the
    // testbed's does: until then the motors are at zero anyway.
    if (watchdog_pending && m.header.type == supervisor.config().feed) {
      watchdog_pending = false;
      supervisor.arm(t);
      log("board-emu: session with " + to_string(r.from) + " running: first " + to_string(m.header.type) +
          " after the ARM");
    }
    if (const auto* a = std::get_if<ArmMessage>(&m.payload)) {
      AckMessage ack{MessageType::kArm, m.header.sequence, a->token, AckResult::kAccepted, 0};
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
      send(AckMessage{MessageType::kDisarm, m.header.sequence, dis->token, AckResult::kAccepted, received_feed});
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
    send(WheelCommandMessage{state_sequence, CommandKind::kWheelSpeeds, w.left, w.right, received_feed});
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
    e.received = received_feed;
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
  std::optional<SessionKey> session_key;  // the live session's, with a key only
  std::uint32_t outside_sequence = 0;
  std::uint64_t version_answers = 0, unauthenticated_logged = 0;
  std::uint32_t received_feed = 0;        // the session's accepted commands (or states)
  std::array<Challenge, 8> challenges{};
  bool drop_commands = config.drop_commands_fraction > 0.0;
  std::mt19937_64 rng{config.seed ^ 0x9E3779B97F4A7C15ull};  // the receive-side drops only
  std::uniform_real_distribution<double> drop_draw{0.0, 1.0};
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
  s.summary.link.version_mismatch += s.version_answers;
  if (s.injector) s.summary.injected = s.injector->counts();
  return s.summary;
}

}  // namespace trackbench::hil
