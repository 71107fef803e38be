#include "hil/bridge.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace trackbench::hil {

namespace {

// A tick never reads more than this many datagrams: a flood (or a bug on the board) cannot keep
// the loop in receive; the rest stays in the bounded kernel queue for the next tick.
constexpr int kMaxDatagramsPerTick = 64;

std::string seconds_text(double s) {
  std::ostringstream o;
  o << s << " s";
  return o.str();
}

}  // namespace

const char* to_string(HilMode mode) {
  switch (mode) {
    case HilMode::kOff: return "off";
    case HilMode::kControllerOnBoard: return "controller_on_board";
    case HilMode::kPlantOnBoard: return "plant_on_board";
  }
  return "?";
}

std::optional<HilMode> parse_hil_mode(const std::string& text) {
  if (text == "off") return HilMode::kOff;
  if (text == "controller_on_board") return HilMode::kControllerOnBoard;
  if (text == "plant_on_board") return HilMode::kPlantOnBoard;
  return std::nullopt;
}

std::vector<ParamSpec> hil_param_specs() {
  return {
      ParamSpec::string("mode", std::string("off"),
                        "off: all simulated. controller_on_board: the board runs the controller "
                        "and drives the simulated robot (classic HIL). plant_on_board: the "
                        "testbed's controller drives the real robot through the board.")
          .one_of({"off", "controller_on_board", "plant_on_board"}),
      ParamSpec::string("board_address", std::string("127.0.0.1"),
                        "IPv4 address of the board (dotted quad). Only datagrams from this "
                        "address and board_port are accepted; a wrong value trips the watchdog "
                        "at the start of the run."),
      ParamSpec::integer("board_port", 47810, "UDP port of the board.").at_least(1).at_most(65535),
      ParamSpec::string("bind_address", std::string("127.0.0.1"),
                        "Local IPv4 address to bind. 127.0.0.1 keeps the link on this machine; "
                        "use the address of the interface facing the board, or 0.0.0.0 (every "
                        "interface) only when you mean it."),
      ParamSpec::integer("bind_port", 0, "Local UDP port, 0: any free port (the board learns it "
                                         "from the ARM).")
          .at_least(0)
          .at_most(65535),
      ParamSpec::number("timeout_s", 0.05, "s",
                        "Watchdog: with no valid command (controller_on_board) or encoder reading "
                        "(plant_on_board) for this long, the wheel commands go to zero and a fault "
                        "latches until re-armed. Too short trips on ordinary jitter; too long lets "
                        "the robot run blind.")
          .greater_than(0.0)
          .at_most(10.0),
      ParamSpec::number("reply_timeout_s", 0.008, "s",
                        "How long a tick waits for the board's answer; the rest of the period is "
                        "left for the physics. Longer than the period makes ticks miss their "
                        "deadlines.")
          .greater_than(0.0),
      ParamSpec::string("pacing", std::string("wall_clock"),
                        "wall_clock: each tick starts at its absolute time on the monotonic clock "
                        "(needed with a real board); none: as fast as the board answers (an "
                        "emulator on loopback).")
          .one_of({"wall_clock", "none"}),
      ParamSpec::number("arm_timeout_s", 1.0, "s",
                        "How long to wait for the board to acknowledge ARM before giving up.")
          .greater_than(0.0)
          .at_most(60.0),
      ParamSpec::string("plant_command", std::string("motor_inputs"),
                        "plant_on_board: send the wheel loops' motor inputs u (motor_inputs), or "
                        "the desired wheel speeds for the board's own wheel loops (wheel_speeds).")
          .one_of({"motor_inputs", "wheel_speeds"}),
      ParamSpec::string("key_file", std::string("none"),
                        "File holding the session key shared with the board: one line of 32 to "
                        "128 hex digits, readable by its owner only (chmod 600). With it only a "
                        "board holding the same key is armed, every datagram of the session is "
                        "authenticated, and another process can neither take the board nor drive "
                        "the wheels. none: an unauthenticated session (a board with a key refuses "
                        "it; a board without one can be taken by any local process). Relative "
                        "paths are from the working directory (a file named none: ./none).")
  };
}

ParamSetCheck hil_param_check() {
  return [](const ParamSet& p) -> std::string {
    if (!parse_endpoint(p.string("board_address"), p.integer("board_port")))
      return "board_address: expected a dotted-quad IPv4 address, got \"" +
             p.string("board_address") + "\"";
    if (!parse_endpoint(p.string("bind_address"), p.integer("bind_port")))
      return "bind_address: expected a dotted-quad IPv4 address, got \"" +
             p.string("bind_address") + "\"";
    if (!(p.number("reply_timeout_s") < p.number("timeout_s")))
      return "reply_timeout_s: must be shorter than timeout_s (" +
             seconds_text(p.number("timeout_s")) + "), got " +
             seconds_text(p.number("reply_timeout_s"));
    if (p.string("key_file") != "none") {
      try {
        load_key_file(p.string("key_file"));
      } catch (const std::exception& e) {
        return std::string("key_file: ") + e.what();
      }
    }
    return "";
  };
}

BridgeConfig bridge_config(const ParamSet& p, double period_s) {
  if (const std::string e = hil_param_check()(p); !e.empty())
    throw std::invalid_argument("hil." + e);
  BridgeConfig c;
  c.mode = *parse_hil_mode(p.string("mode"));
  c.board = *parse_endpoint(p.string("board_address"), p.integer("board_port"));
  c.bind = *parse_endpoint(p.string("bind_address"), p.integer("bind_port"));
  c.period_s = period_s;
  c.timeout_s = p.number("timeout_s");
  c.reply_timeout_s = p.number("reply_timeout_s");
  c.pacing = p.string("pacing") == "none" ? Pacing::kNone : Pacing::kWallClock;
  c.arm_timeout_s = p.number("arm_timeout_s");
  c.plant_command = p.string("plant_command") == "wheel_speeds" ? CommandKind::kWheelSpeeds
                                                                : CommandKind::kMotorInputs;
  if (p.string("key_file") != "none") {
    c.key_file = p.string("key_file");
    c.key = load_key_file(c.key_file);
  }
  return c;
}

namespace {
LinkConfig link_config(const BridgeConfig& c) {
  LinkConfig l;
  l.peer = c.board;
  l.feed = c.mode == HilMode::kPlantOnBoard ? MessageType::kEncoder : MessageType::kWheelCommand;
  l.timeout_s = c.timeout_s;
  return l;
}
}  // namespace

BoardBridge::BoardBridge(const BridgeConfig& config)
    : config_(config),
      socket_(config.bind),
      supervisor_(link_config(config)),
      epoch_(Clock::now()) {
  if (config_.mode == HilMode::kOff) throw std::invalid_argument("hil: BoardBridge with mode off");
  // Only the board's datagrams reach this socket: the kernel drops every other sender's before
  // they are queued, so a local process can neither flood the queue nor be read at all. The
  // supervisor still checks the source, for a socket that is not connected (the emulator's).
  socket_.connect_to(config_.board);
  if (config_.pacing == Pacing::kWallClock)
    pacer_ = std::make_unique<Pacer>(
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config_.period_s)),
        config_.log_missed_deadlines ? Pacer::Log{} : [](const std::string&) {});
}

double BoardBridge::now_s() const {
  return std::chrono::duration<double>(Clock::now() - epoch_).count();
}

BoardBridge::Clock::time_point BoardBridge::capped(Clock::time_point deadline) const {
  // Never wait past the watchdog: the safe stop happens at its deadline, not a tick later.
  const double wd = supervisor_.watchdog_deadline_s();
  if (!std::isfinite(wd)) return deadline;
  // Rounded up, plus a microsecond: waking a hair before the deadline would find the watchdog
  // not yet due and push the safe stop to the next tick.
  const auto wd_point = epoch_ +
                        std::chrono::ceil<Clock::duration>(std::chrono::duration<double>(wd)) +
                        std::chrono::microseconds(1);
  return wd_point < deadline ? wd_point : deadline;
}

void BoardBridge::send(const Payload& payload) {
  ++sequence_;  // starts at 1; wraps to 0 after 2^32 - 1 like any serial number
  const double t = now_s();
  const Datagram d = encode(sequence_, t, payload, session_key_ ? &*session_key_ : nullptr);
  last_sent_sequence_ = sequence_;
  const bool sent = socket_.send_to(config_.board, d.data(), d.size);
  if (sent)
    supervisor_.on_sent(sequence_, t);
  else
    supervisor_.on_send_failure();
  // Only what left this socket can be lost on the way to the board.
  if (counting_feed_ && sent &&
      (std::holds_alternative<WheelCommandMessage>(payload) || std::holds_alternative<StateMessage>(payload))) {
    ++feed_sent_;
    feed_marks_[sequence_ % feed_marks_.size()] = FeedMark{sequence_, feed_sent_, true};
  }
}

void BoardBridge::note_board_received(std::uint32_t ack, std::uint32_t received) {
  const FeedMark& m = feed_marks_[ack % feed_marks_.size()];
  if (!m.valid || m.sequence != ack) return;  // older than the last 256 sent, or not a feed datagram
  board_expected_ = m.total;
  board_received_ = received;
}

std::optional<Message> BoardBridge::receive_one(Clock::time_point deadline, bool* timed_out) {
  std::array<std::uint8_t, 256> buffer{};  // larger than any message: longer ones are malformed
  const auto r = socket_.receive_until(buffer.data(), buffer.size(), deadline);
  *timed_out = r.status != UdpSocket::Status::kDatagram;
  if (r.status != UdpSocket::Status::kDatagram) return std::nullopt;
  const Decoded d = r.datagram_size > buffer.size() ? oversized(r.datagram_size)
                                                    : decode(buffer.data(), r.size);
  // With a session key every datagram of the board but the handshake's first steps must carry
  // its tag: a forged one (a raw socket can fake the board's address) is counted and dropped.
  const bool authentic = !session_key_ || !d.ok() || r.from != config_.board || !needs_tag(d.message) ||
                         verify_datagram_tag(*session_key_, buffer.data(), r.size);
  const auto verdict = supervisor_.on_datagram(r.from, d, now_s(), authentic);
  if (verdict == LinkSupervisor::Verdict::kUnauthenticated)
    last_problem_ = "from " + to_string(r.from) + ": a " + to_string(d.message.header.type) +
                    " with a wrong session tag: dropped";
  if (verdict == LinkSupervisor::Verdict::kVersionMismatch ||
      verdict == LinkSupervisor::Verdict::kMalformed)
    last_problem_ = "from " + to_string(r.from) + ": " + describe(d);
  if (verdict == LinkSupervisor::Verdict::kSequenceAnomaly)
    last_problem_ = "from " + to_string(r.from) + ": sequence " +
                    std::to_string(d.message.header.sequence) + " jumps more than " +
                    std::to_string(kSequenceJumpLimit) + " from the newest accepted: dropped";
  if (verdict != LinkSupervisor::Verdict::kAccepted) return std::nullopt;
  if (const auto* c = std::get_if<WheelCommandMessage>(&d.message.payload))
    note_board_received(c->ack_sequence, c->received);
  if (const auto* e = std::get_if<EncoderMessage>(&d.message.payload))
    note_board_received(e->ack_sequence, e->received);
  return d.message;
}

BoardBridge::Clock::time_point BoardBridge::begin_tick() {
  const auto start = pacer_ ? pacer_->wait_next() : Clock::now();
  if (pacer_) supervisor_.set_deadline_misses(pacer_->missed_deadlines());
  // The watchdog starts with the first exchange after the ACK, not at the ACK: whatever the
  // caller does between arm() and its first tick is not time the board failed to answer.
  if (watchdog_pending_) {
    watchdog_pending_ = false;
    supervisor_.arm(now_s());
  }
  return start;
}

BoardBridge::ArmOutcome BoardBridge::arm() {
  supervisor_.forget_sequence();
  session_key_.reset();
  counting_feed_ = false;
  ++arm_token_;
  const std::string board = "hil: board " + to_string(config_.board);
  const Nonce nonce = random_nonce();
  const std::uint64_t mismatches_before = supervisor_.version_mismatches();
  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(config_.arm_timeout_s));
  const auto resend = std::chrono::milliseconds(100);
  bool challenged = false;  // HELLO answered: ARM is what is (re)sent now
  std::optional<Endpoint> busy_with;  // the last BUSY's session, if the board answered one
  // Bounded: at most arm_timeout_s / 100 ms sends, each followed by waits that end by `end`.
  for (auto next_send = start; Clock::now() < end;) {
    if (Clock::now() >= next_send) {
      if (challenged)
        send(ArmMessage{arm_token_, config_.timeout_s});
      else
        send(HelloMessage{arm_token_, nonce});
      next_send = Clock::now() + resend;
    }
    const auto wait_until = next_send < end ? next_send : end;
    for (int i = 0; i < kMaxDatagramsPerTick; ++i) {
      bool timed_out = false;
      const auto m = receive_one(wait_until, &timed_out);
      if (timed_out) break;
      if (supervisor_.version_mismatches() > mismatches_before)
        return {false, board + " refused: " + last_problem_};
      if (!m) continue;
      if (const auto* busy = std::get_if<BusyMessage>(&m->payload); busy && busy->token == arm_token_) {
        // Asked again until arm_timeout_s: a session whose testbed was killed ends after the
        // board's session timeout (1 s, as long as arm_timeout_s), and this run then arms.
        busy_with = Endpoint{busy->session_address, static_cast<std::uint16_t>(busy->session_port)};
        continue;
      }
      if (const auto* c = std::get_if<ChallengeMessage>(&m->payload); c && c->token == arm_token_) {
        if (challenged) continue;  // the answer to a resent HELLO: the first one counts
        const bool board_has_key = (c->flags & kChallengeKeyRequired) != 0;
        if (board_has_key && !config_.key)
          return {false, board + " accepts only authenticated sessions: set hil.key_file to a file "
                                 "holding the board's key"};
        if (!board_has_key && config_.key)
          return {false, board + " has no session key, but hil.key_file (" + config_.key_file +
                             ") is set: an unauthenticated session is refused"};
        if (config_.key) session_key_ = derive_session_key(*config_.key, nonce, c->nonce);
        challenged = true;
        // The board's numbering from its ACK on: what it numbered between the CHALLENGE and the
        // ACK went elsewhere (a heartbeat before the session was ours) and is no loss of this run.
        supervisor_.forget_sequence();
        next_send = Clock::now();  // ARM at once
        break;
      }
      const auto* ack = std::get_if<AckMessage>(&m->payload);
      if (ack == nullptr || ack->acked_type != MessageType::kArm || ack->token != arm_token_)
        continue;
      if (ack->result == AckResult::kRefusedNotAuthenticated)
        return {false, board + " refused the ARM as not authenticated: hil.key_file (" + config_.key_file +
                           ") does not hold the board's key"};
      if (ack->result != AckResult::kAccepted)
        return {false, board + " refused ARM (result " +
                           std::to_string(static_cast<std::uint32_t>(ack->result)) + ")"};
      // With a key, an accepted ACK got here only with a valid tag: the board holds the key too.
      watchdog_pending_ = true;  // armed: the watchdog starts with the first exchange
      held_command_ = WheelCommandMessage{};
      counting_feed_ = true;
      feed_sent_ = 0;
      feed_marks_ = {};
      board_expected_ = board_received_ = 0;
      return {true, ""};
    }
  }
  if (busy_with && !challenged)
    return {false, board + " is busy with another session (from " + to_string(*busy_with) +
                       "): still busy after " + seconds_text(config_.arm_timeout_s) + "; this run did not arm it"};
  std::string why = board + " did not acknowledge ARM within " + seconds_text(config_.arm_timeout_s);
  if (!last_problem_.empty()) why += " (last problem: " + last_problem_ + ")";
  else if (!challenged)
    why += " (no answer to its HELLO: is it running, on this port, and speaking protocol version " +
           std::to_string(kProtocolVersion) + "?)";
  return {false, why};
}

void BoardBridge::disarm() {
  watchdog_pending_ = false;
  supervisor_.disarm();
  send(DisarmMessage{arm_token_, 0});
  const auto end = Clock::now() + std::chrono::milliseconds(200);
  for (int i = 0; i < kMaxDatagramsPerTick; ++i) {
    bool timed_out = false;
    const auto m = receive_one(end, &timed_out);
    if (timed_out) return;
    if (!m) continue;
    const auto* ack = std::get_if<AckMessage>(&m->payload);
    if (ack != nullptr && ack->acked_type == MessageType::kDisarm) {
      // The session's final count: every command or state sent before the DISARM.
      if (counting_feed_) {
        board_expected_ = feed_sent_;
        board_received_ = ack->received;
      }
      counting_feed_ = false;
      return;
    }
  }
  counting_feed_ = false;
}

ControllerTick BoardBridge::exchange(const StateMessage& state) {
  const auto start = begin_tick();
  supervisor_.update(now_s());
  send(state);
  const std::uint32_t asked = last_sent_sequence_;
  const auto reply_deadline =
      start + std::chrono::duration_cast<Clock::duration>(
                  std::chrono::duration<double>(config_.reply_timeout_s));
  ControllerTick tick;
  for (int i = 0; i < kMaxDatagramsPerTick; ++i) {
    bool timed_out = false;
    const auto m = receive_one(capped(reply_deadline), &timed_out);
    if (timed_out) break;
    if (!m) continue;
    if (const auto* c = std::get_if<WheelCommandMessage>(&m->payload)) {
      // Any newer command is the board's latest word, even one answering an older state that
      // arrived late; the wait ends when the answer to this tick's state is in.
      held_command_ = *c;
      tick.fresh = true;
      if (c->ack_sequence == asked) break;
    }
  }
  tick.safe_stop = supervisor_.update(now_s());
  if (tick.safe_stop) {
    tick.command = WheelCommandMessage{};  // zero wheel speeds: the safe stop
    tick.command.kind = CommandKind::kWheelSpeeds;
  } else {
    tick.command = held_command_;
  }
  supervisor_.count_tick(tick.fresh);
  return tick;
}

PlantTick BoardBridge::exchange(const WheelCommandMessage& command) {
  const auto start = begin_tick();
  PlantTick tick;
  tick.safe_stop = supervisor_.update(now_s());
  WheelCommandMessage out = command;
  out.kind = config_.plant_command;
  if (tick.safe_stop) out.left = out.right = 0.0;
  send(out);
  const auto reply_deadline =
      start + std::chrono::duration_cast<Clock::duration>(
                  std::chrono::duration<double>(config_.reply_timeout_s));
  for (int i = 0; i < kMaxDatagramsPerTick; ++i) {
    bool timed_out = false;
    // The board runs on its own clock: once a reading is in, only drain what is already queued.
    const auto deadline = tick.fresh ? Clock::now() : capped(reply_deadline);
    const auto m = receive_one(deadline, &timed_out);
    if (timed_out) break;
    if (!m) continue;
    if (const auto* e = std::get_if<EncoderMessage>(&m->payload)) {
      latest_encoder_ = *e;
      tick.fresh = true;
    }
  }
  tick.encoder = latest_encoder_;
  tick.safe_stop = supervisor_.update(now_s()) || tick.safe_stop;
  supervisor_.count_tick(tick.fresh);
  return tick;
}

LinkStats BoardBridge::stats() const {
  LinkStats s = supervisor_.stats();
  if (pacer_) s.deadline_misses = pacer_->missed_deadlines();
  s.board_expected = board_expected_;
  s.board_received = board_received_;
  return s;
}

}  // namespace trackbench::hil
