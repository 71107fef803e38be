// trackbench-hil-rtt: runs the board emulator in a thread and the bridge in this one, over
// 127.0.0.1, for a number of 10 ms ticks, and prints the round-trip time, its jitter, the
// deadline misses and (with --stop-after) the time from the board's last packet to safe stop.
//
//   trackbench-hil-rtt --ticks 3000
//   trackbench-hil-rtt --ticks 300 --stop-after 1.5
#include <CLI/CLI.hpp>

#include <iostream>
#include <thread>

#include "controllers/controller.h"
#include "hil/board_emulator.h"
#include "hil/bridge.h"

int main(int argc, char** argv) {
  using namespace trackbench;
  using namespace trackbench::hil;
  CLI::App app{"Loopback round-trip time of the HIL bridge against the board emulator"};
  int ticks = 1000;
  std::string pacing = "wall_clock";
  double loss_pct = 0.0, jitter_ms = 0.0, stop_after_s = -1.0;
  std::uint64_t seed = 1;
  app.add_option("--ticks", ticks, "10 ms ticks to run")->check(CLI::Range(1, 1000000))->capture_default_str();
  app.add_option("--pacing", pacing, "wall_clock or none")->check(CLI::IsMember({"wall_clock", "none"}))->capture_default_str();
  app.add_option("--loss", loss_pct, "emulator: packet loss [%]")->check(CLI::Range(0.0, 100.0));
  app.add_option("--jitter-ms", jitter_ms, "emulator: extra delay uniform in [0, jitter] [ms]");
  app.add_option("--stop-after", stop_after_s, "emulator: go silent after [s] (measures stop time)");
  app.add_option("--seed", seed, "fault injector seed")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  BoardEmulatorConfig bc;
  bc.mode = BoardMode::kControllerOnBoard;
  bc.controller = "open_loop";
  ParamSet p = defaults_of(find_controller("open_loop")->params);
  p.set("schedule", NumberMatrix{{0.0, 0.1, 0.2}});
  bc.controller_params = p;
  bc.faults.loss_fraction = loss_pct / 100.0;
  bc.faults.jitter_s = jitter_ms / 1e3;
  bc.faults.stop_after_s = stop_after_s;
  bc.seed = seed;
  bc.duration_s = ticks * 0.01 + 30.0;
  BoardEmulator board(bc);
  std::thread thread([&] { board.run(); });

  BridgeConfig c;
  c.mode = HilMode::kControllerOnBoard;
  c.board = board.local_endpoint();
  c.pacing = pacing == "none" ? Pacing::kNone : Pacing::kWallClock;
  int rc = 0;
  {
    BoardBridge bridge(c);
    if (const auto a = bridge.arm(); !a.ok) {
      std::cerr << a.message << '\n';
      rc = 1;
    } else {
      StateMessage s;
      for (int k = 0; k < ticks; ++k) {
        s.t_s = 0.01 * k;
        bridge.exchange(s);
      }
      bridge.disarm();
      const LinkStats st = bridge.stats();
      std::cout << "ticks " << st.ticks << ", stale " << st.stale_ticks << ", lost " << st.lost
                << ", deadline misses " << st.deadline_misses << ", faults " << st.faults << "\n"
                << "rtt    [ms]: median " << st.rtt_s.median * 1e3 << ", p99 " << st.rtt_s.p99 * 1e3
                << ", max " << st.rtt_s.max * 1e3 << " (" << st.rtt_s.count << " samples)\n"
                << "jitter [ms]: median " << st.jitter_s.median * 1e3 << ", p99 "
                << st.jitter_s.p99 * 1e3 << ", max " << st.jitter_s.max * 1e3 << "\n";
      if (st.faults > 0)
        std::cout << "stop   [ms]: last valid packet -> safe stop " << st.max_stop_latency_s * 1e3
                  << "\n";
    }
  }
  board.request_stop();
  thread.join();
  return rc;
}
