// The testbed's side of the HIL link, called by the simulation loop once per tick.
//
//   hil::BoardBridge bridge(hil::bridge_config(scenario_hil_params, period_s));
//   if (auto a = bridge.arm(); !a.ok) -> end the run with a.message
//   every tick:  controller_on_board: auto r = bridge.exchange(state_message);   (r.command)
//                plant_on_board:      auto r = bridge.exchange(wheel_command);   (r.encoder)
//   bridge.disarm();  then bridge.stats() -> metrics.json (hil::json_fields / flat_metrics)
//
// exchange() paces the tick itself (pacing: wall_clock): it sleeps until the tick's absolute
// start, sends, and waits at most reply_timeout_s for the answer, never past the watchdog's
// deadline. Nothing else in the loop should sleep.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/params.h"
#include "hil/auth.h"
#include "hil/link.h"
#include "hil/pacer.h"
#include "hil/protocol.h"
#include "hil/udp_socket.h"

namespace trackbench::hil {

enum class HilMode { kOff, kControllerOnBoard, kPlantOnBoard };
enum class Pacing { kWallClock, kNone };
const char* to_string(HilMode mode);
std::optional<HilMode> parse_hil_mode(const std::string& text);

struct BridgeConfig {
  HilMode mode = HilMode::kOff;
  Endpoint board{0x7F000001u, 47810};
  Endpoint bind{0x7F000001u, 0};
  double period_s = 0.01;         // the control period
  double timeout_s = 0.05;        // watchdog: no valid command (or encoder reading) for this long
  double reply_timeout_s = 0.008; // per-tick wait for the answer; leaves the rest for physics
  Pacing pacing = Pacing::kWallClock;
  double arm_timeout_s = 1.0;     // how long arm() waits for the board's ACK
  CommandKind plant_command = CommandKind::kMotorInputs;  // what plant_on_board sends
  bool log_missed_deadlines = true;  // a line on stderr per missed deadline (off: --quiet)
  // The key shared with the board (hil.key_file, "none": empty here); empty: an unauthenticated session, which a
  // board with a key refuses (docs/hil-protocol.md, "Sessions and keys").
  std::string key_file;
  std::optional<SharedKey> key;
};

// The scenario's `hil:` section. Keys: mode, board_address, board_port, bind_address,
// bind_port, timeout_s, reply_timeout_s, pacing, arm_timeout_s, plant_command, key_file.
std::vector<ParamSpec> hil_param_specs();
// Cross-key rules: addresses are IPv4, reply_timeout_s < timeout_s, key_file (if set) holds a
// key and is private to its owner. Returns "key: message" or "".
ParamSetCheck hil_param_check();
// Validated parameters -> config. Throws std::invalid_argument("hil.board_address: ...") for
// what hil_param_check() would reject, so a caller that skipped the check still gets context.
BridgeConfig bridge_config(const ParamSet& hil, double period_s);

// What a controller_on_board tick gives the loop.
struct ControllerTick {
  WheelCommandMessage command;  // the command to apply this tick; zero wheel speeds when safe_stop
  bool fresh = false;           // a new command arrived this tick (else the last one is held)
  bool safe_stop = false;       // watchdog tripped (latched) or not armed: command is zero
};

// What a plant_on_board tick gives the loop.
struct PlantTick {
  std::optional<EncoderMessage> encoder;  // newest reading so far (empty before the first)
  bool fresh = false;                     // `encoder` arrived during this tick
  bool safe_stop = false;                 // the testbed sent zero commands this tick
};

class BoardBridge {
 public:
  using Clock = std::chrono::steady_clock;

  // Binds the local socket and connects it to the board, so the kernel delivers only the
  // board's datagrams (throws std::runtime_error naming the endpoint if it cannot).
  explicit BoardBridge(const BridgeConfig& config);
  Endpoint local_endpoint() const { return socket_.local_endpoint(); }

  struct ArmOutcome {
    bool ok = false;
    std::string message;  // why not: "board 127.0.0.1:47810 did not acknowledge ARM within 1 s"
  };
  // The explicit (re-)arm handshake: HELLO until the board's CHALLENGE (or BUSY), then ARM,
  // tagged with the session key, until its ACK (each resent every 100 ms, for at most
  // arm_timeout_s in all). Clears a latched fault. A board of another protocol version, a busy
  // board, and a board that cannot prove the key (with hil.key_file set) are refused.
  // The watchdog starts with the first exchange() after it, so call it right before the loop.
  ArmOutcome arm();
  // Best effort: DISARM, and up to 0.2 s for its ACK. Commands are zero from here on.
  void disarm();

  ControllerTick exchange(const StateMessage& state);      // mode controller_on_board
  PlantTick exchange(const WheelCommandMessage& command);  // mode plant_on_board

  bool safe_stop() const { return supervisor_.safe_stop(); }
  bool fault_latched() const { return supervisor_.faulted(); }
  LinkStats stats() const;
  const BridgeConfig& config() const { return config_; }
  // Last problem seen on the link, for the run's log ("bad version: ..."), empty if none.
  const std::string& last_problem() const { return last_problem_; }

 private:
  double now_s() const;
  Clock::time_point begin_tick();
  void send(const Payload& payload);
  // Receives one datagram until `deadline`; returns the accepted message, if any.
  std::optional<Message> receive_one(Clock::time_point deadline, bool* timed_out);
  // The board's report of what it received: `ack` is the sequence of ours it answers.
  void note_board_received(std::uint32_t ack, std::uint32_t received);
  Clock::time_point capped(Clock::time_point deadline) const;

  BridgeConfig config_;
  UdpSocket socket_;
  LinkSupervisor supervisor_;
  std::unique_ptr<Pacer> pacer_;
  Clock::time_point epoch_;
  std::uint32_t sequence_ = 0;
  std::uint32_t arm_token_ = 0;
  bool watchdog_pending_ = false;  // ACKed: the next exchange starts the watchdog
  std::uint32_t last_sent_sequence_ = 0;
  WheelCommandMessage held_command_;
  std::optional<EncoderMessage> latest_encoder_;
  std::string last_problem_;
  std::optional<SessionKey> session_key_;  // from the CHALLENGE on, with a key only
  // What the board's counts are compared with: the feed datagrams (commands or states) sent
  // since the ARM's ACK, and by sequence the running total at each of the last 256 sent.
  std::uint64_t feed_sent_ = 0;
  struct FeedMark {
    std::uint32_t sequence = 0;
    std::uint64_t total = 0;
    bool valid = false;
  };
  std::array<FeedMark, 256> feed_marks_{};
  bool counting_feed_ = false;
  std::uint64_t board_expected_ = 0, board_received_ = 0;
};

}  // namespace trackbench::hil
