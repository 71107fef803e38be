// The board's side of the HIL protocol, over UDP, as the NI myRIO would speak it:
//  * controller_on_board: receives STATE, runs one of trackbench's controllers (by registry
//    name) and inverse kinematics, answers WHEEL_COMMAND;
//  * plant_on_board: receives WHEEL_COMMAND, steps the paper's motor model per wheel and the
//    unicycle kinematics every period on its own clock, and sends ENCODER readings, with its
//    own watchdog on the commands (safe stop, latched until the next ARM) as a robot must have.
// Faults (loss, delay, jitter, duplication, reordering, corruption, stall, stop) are injected on
// its send path. The class runs in a thread of a test process: bind port 0, read local_endpoint().
//
// Sessions: it serves one testbed at a time, for as many runs as it lives. An ARM from the
// configured peer address (and port, unless it is 0) while no session is live starts a session
// bound to that sender's address and port; from then on only that endpoint is heard, so a
// second process's ARM (or DISARM, or anything) cannot take the board over. The session ends at
// the peer's DISARM or after session_timeout_s without a valid datagram from it (a testbed that
// was killed): the motors go to zero and the next ARM from anyone allowed starts a new session.
// A session starts with HELLO (answered with CHALLENGE and a fresh nonce) and then an ARM; with
// a key the ARM must carry the tag of the session key derived from both nonces, and every
// datagram of the session is tagged and checked. A HELLO or ARM from anyone else while a session
// is live is answered BUSY, naming the session's testbed.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/motor_model.h"
#include "core/params.h"
#include "core/types.h"
#include "hil/auth.h"
#include "hil/faults.h"
#include "hil/link.h"
#include "hil/udp_socket.h"

namespace trackbench::hil {

enum class BoardMode { kControllerOnBoard, kPlantOnBoard };
std::optional<BoardMode> parse_board_mode(const std::string& text);
const char* to_string(BoardMode mode);

// The paper's identified motor (section V) read with C = [1 0], D = 0 (state 1 is the wheel
// speed, see /work/shared/paper-notes.md), Ts = 10 ms.
MotorModelParams paper_motor_params();

struct BoardEmulatorConfig {
  BoardMode mode = BoardMode::kControllerOnBoard;
  Endpoint bind{0x7F000001u, 0};
  // The testbed. Port 0: the sender of the ARM that starts a session is the peer (until the
  // session ends); otherwise only that port may start one.
  Endpoint peer{0x7F000001u, 0};
  double session_timeout_s = 1.0;  // a live session with no valid datagram for this long ends
  std::string controller = "polar";              // controller_on_board: registry name
  std::optional<ParamSet> controller_params;     // empty: the controller's defaults
  DiffDriveGeometry geometry;
  double period_s = 0.01;                        // the board's loop (plant_on_board)
  MotorModelParams motor = paper_motor_params(); // plant_on_board, both wheels
  std::uint32_t counts_per_rev = 2048;           // simulated encoder resolution
  bool odometry = true;                          // false: ENCODER carries NaN pose ("none")
  // plant_on_board: step the motors once per WHEEL_COMMAND received (and answer at once) instead
  // of every period_s on the board's clock. A real board runs on its clock; lockstep makes a
  // loopback run immune to the host's scheduling stalls, so an identification log has exactly
  // one board step per testbed tick (scripts/identify_board --emulator).
  bool lockstep = false;
  Pose2 start_pose;
  FaultConfig faults;
  // The key shared with the testbeds allowed to arm the board; empty: unauthenticated sessions.
  std::optional<SharedKey> key;
  // Fault on the receive side: this share of the session's commands (plant_on_board) or states
  // (controller_on_board) is dropped on arrival, as a flooded link or a full queue would.
  double drop_commands_fraction = 0.0;
  std::uint64_t seed = 1;
  double duration_s = 60.0;                      // run() returns after this long at the latest
  double heartbeat_period_s = 0.1;
  // One line per session event ("session with 127.0.0.1:40000 armed", "... running: first STATE
  // after the ARM", "... ended: DISARM") and per ARM ignored because a session is live (the
  // first 10). Empty: silent.
  std::function<void(const std::string&)> log;
};

struct BoardSummary {
  double elapsed_s = 0.0;
  std::uint64_t states = 0, commands_received = 0, commands_sent = 0, encoders_sent = 0,
                heartbeats_sent = 0, arms = 0, disarms = 0, sessions = 0, arms_refused_busy = 0,
                hellos = 0, busy_answers = 0, arms_refused_unauthenticated = 0, commands_dropped = 0;
  LinkStats link;       // what the board saw of the testbed
  FaultCounts injected; // what the fault injector did to the board's datagrams
  std::string line(BoardMode mode) const;  // the one-line summary printed by the CLI
};

class BoardEmulator {
 public:
  // Binds and creates the controller. Throws std::runtime_error (socket) or
  // std::invalid_argument (unknown controller, bad parameters, bad motor model).
  explicit BoardEmulator(BoardEmulatorConfig config);
  ~BoardEmulator();
  BoardEmulator(const BoardEmulator&) = delete;
  BoardEmulator& operator=(const BoardEmulator&) = delete;

  Endpoint local_endpoint() const;
  // Serves until duration_s has passed or request_stop() is called; returns the summary.
  BoardSummary run();
  // Thread-safe; run() returns within about 20 ms.
  void request_stop() { stop_.store(true); }

 private:
  struct Impl;
  BoardEmulatorConfig config_;
  std::atomic<bool> stop_{false};
  std::unique_ptr<Impl> impl_;  // the socket, controller and motor states
};

}  // namespace trackbench::hil
