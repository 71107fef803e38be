// trackbench-board-emu: the board's side of the HIL protocol on loopback (or a LAN), as the NI
// myRIO would speak it. See docs/hil-protocol.md.
//
//   trackbench-board-emu --mode controller_on_board --port 47810 --controller polar
//   trackbench-board-emu --mode plant_on_board --port 47810 --loss 10 --jitter-ms 2 --seed 7
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <iostream>
#include <thread>

#include "apps/cli_checks.h"
#include "hil/board_emulator.h"

namespace {
std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) { g_interrupted.store(true); }
}  // namespace

int main(int argc, char** argv) {
  using namespace trackbench::hil;
  using trackbench::cli::finite_in;
  CLI::App app{"trackbench board emulator: speaks the board's side of the HIL protocol"};
  std::string mode = "controller_on_board";
  std::string bind_address = "127.0.0.1";
  int bind_port = 47810;
  std::string peer_address = "127.0.0.1";
  int peer_port = 0;
  std::string controller = "polar";
  double loss_pct = 0, delay_ms = 0, jitter_ms = 0, duplicate_pct = 0, reorder_pct = 0,
         corrupt_pct = 0, stall_after_s = -1, stall_for_s = 0.5, stop_after_s = -1;
  std::uint64_t seed = 1;
  double duration_s = 60.0;
  double session_timeout_s = 1.0;
  bool no_odometry = false;
  std::uint32_t counts_per_rev = 2048;

  app.add_option("--mode", mode, "controller_on_board or plant_on_board")
      ->check(CLI::IsMember({"controller_on_board", "plant_on_board"}))
      ->capture_default_str();
  app.add_option("--bind", bind_address, "local IPv4 address (0.0.0.0: every interface)")
      ->capture_default_str();
  app.add_option("--port", bind_port, "local UDP port (0: any, printed at start)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app.add_option("--peer", peer_address, "the testbed's IPv4 address")->capture_default_str();
  app.add_option("--peer-port", peer_port,
                 "the testbed's UDP port; 0: the sender of the ARM that starts a session")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app.add_option("--controller", controller, "controller_on_board: registry name")
      ->capture_default_str();
  // Every number is finite and bounded (NaN passed CLI11's own checks): a delay of 10 s is far
  // beyond any watchdog (the testbed's is at most a few hundred ms), and a day is longer than
  // any emulated session.
  constexpr double kMaxDelayMs = 10000.0;
  constexpr double kDayS = 86400.0;
  app.add_option("--loss", loss_pct, "fault: packet loss [%]")->check(finite_in(0.0, 100.0));
  app.add_option("--delay-ms", delay_ms, "fault: fixed extra delay [ms]")->check(finite_in(0.0, kMaxDelayMs));
  app.add_option("--jitter-ms", jitter_ms, "fault: extra delay uniform in [0, jitter] [ms]")
      ->check(finite_in(0.0, kMaxDelayMs));
  app.add_option("--duplicate", duplicate_pct, "fault: datagrams sent twice [%]")
      ->check(finite_in(0.0, 100.0));
  app.add_option("--reorder", reorder_pct, "fault: datagrams held back 15 ms [%]")
      ->check(finite_in(0.0, 100.0));
  app.add_option("--corrupt", corrupt_pct, "fault: datagrams with 1-3 bit flips [%]")
      ->check(finite_in(0.0, 100.0));
  app.add_option("--stall-after", stall_after_s, "fault: stop sending after this many seconds... (-1: never)")
      ->check(finite_in(-1.0, kDayS, "-1: never"));
  app.add_option("--stall-for", stall_for_s, "...for this long, then resume [s]")
      ->check(finite_in(0.0, kDayS))
      ->capture_default_str();
  app.add_option("--stop-after", stop_after_s, "fault: stop sending for good after [s] (-1: never)")
      ->check(finite_in(-1.0, kDayS, "-1: never"));
  app.add_option("--seed", seed, "seed of the fault injector")->capture_default_str();
  app.add_option("--duration", duration_s, "exit after this long [s]")
      ->check(finite_in(0.001, 30 * kDayS))
      ->capture_default_str();
  app.add_option("--session-timeout", session_timeout_s,
                 "a session ends after this long without a valid datagram from its testbed [s]")
      ->check(finite_in(0.01, 3600.0))
      ->capture_default_str();
  app.add_flag("--no-odometry", no_odometry, "plant_on_board: send NaN ('none') as odometry pose");
  app.add_option("--counts-per-rev", counts_per_rev, "plant_on_board: encoder resolution")
      ->capture_default_str();
  std::string key_file;
  app.add_option("--key-file", key_file,
                 "file holding the session key shared with the testbed (hil.key_file): one line of "
                 "32-128 hex digits, chmod 600. Without it sessions are unauthenticated");
  double drop_commands_pct = 0;
  app.add_option("--drop-commands", drop_commands_pct,
                 "fault: the session's commands (or states) dropped on arrival [%]")
      ->check(finite_in(0.0, 100.0));
  bool lockstep = false;
  app.add_flag("--lockstep", lockstep,
               "plant_on_board: step the motors once per command received, not on the board's clock "
               "(loopback identification immune to scheduling stalls)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return trackbench::cli::report_parse_error(app, e, "trackbench-board-emu");
  }

  BoardEmulatorConfig c;
  c.mode = *parse_board_mode(mode);
  const auto bind = parse_endpoint(bind_address, bind_port);
  const auto peer = parse_endpoint(peer_address, peer_port);
  if (!bind || !peer) {
    std::cerr << "board-emu: --bind and --peer take a dotted-quad IPv4 address\n";
    return 2;
  }
  c.bind = *bind;
  c.peer = *peer;
  c.controller = controller;
  c.faults.loss_fraction = loss_pct / 100.0;
  c.faults.delay_s = delay_ms / 1e3;
  c.faults.jitter_s = jitter_ms / 1e3;
  c.faults.duplicate_fraction = duplicate_pct / 100.0;
  c.faults.reorder_fraction = reorder_pct / 100.0;
  c.faults.corrupt_fraction = corrupt_pct / 100.0;
  c.faults.stall_after_s = stall_after_s;
  c.faults.stall_duration_s = stall_for_s;
  c.faults.stop_after_s = stop_after_s;
  c.seed = seed;
  c.duration_s = duration_s;
  c.session_timeout_s = session_timeout_s;
  c.log = [](const std::string& line) { std::cerr << line << std::endl; };
  c.odometry = !no_odometry;
  c.counts_per_rev = counts_per_rev;
  c.lockstep = lockstep;
  c.drop_commands_fraction = drop_commands_pct / 100.0;
  if (!key_file.empty()) {
    try {
      c.key = load_key_file(key_file);
    } catch (const std::exception& e) {
      std::cerr << "trackbench-board-emu: --key-file: " << e.what() << '\n';
      return 2;
    }
  }

  try {
    BoardEmulator board(c);
    if (is_any_address(c.bind))
      std::cerr << "board-emu: warning: listening on every interface (0.0.0.0)\n";
    if (!c.key)
      std::cerr << "board-emu: warning: no --key-file: any local process can arm this board\n";
    std::cerr << "board-emu: " << mode << " listening on " << to_string(board.local_endpoint())
              << "\n";
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    // A watcher turns Ctrl-C into a clean stop, so the summary is still printed.
    std::atomic<bool> done{false};
    std::thread watcher([&] {
      while (!done.load()) {
        if (g_interrupted.load()) board.request_stop();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
    const BoardSummary summary = board.run();
    done.store(true);
    watcher.join();
    std::cout << summary.line(c.mode) << std::endl;
  } catch (const std::exception& e) {
    std::cerr << e.what() << '\n';
    return 1;
  }
  return 0;
}
