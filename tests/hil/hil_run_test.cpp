// run_scenario in the two HIL modes against the board emulator in a thread, over 127.0.0.1 with
// kernel-chosen ports. Each run is a few seconds of simulated time of the paper's circle
// (scenarios/paper/circle_polar.yaml); where wall-clock pacing is not the point the loop runs
// with `hil.pacing: none`, as fast as the emulator answers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hil/board_emulator.h"
#include "hil/remote_plant.h"
#include "sim/run.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;

class BoardThread {
 public:
  explicit BoardThread(hil::BoardEmulatorConfig c) : board_(std::move(c)) {
    thread_ = std::thread([this] { summary_ = board_.run(); });
  }
  ~BoardThread() { stop(); }
  const hil::BoardSummary& stop() {
    board_.request_stop();
    if (thread_.joinable()) thread_.join();
    return summary_;
  }
  int port() const { return board_.local_endpoint().port; }

 private:
  hil::BoardEmulator board_;
  hil::BoardSummary summary_;
  std::thread thread_;
};

const std::string kCircle = trackbench::testing::source_dir() + "/scenarios/paper/circle_polar.yaml";

Scenario circle(double duration_s, std::vector<Override> extra = {}) {
  extra.push_back({"duration_s", std::to_string(duration_s)});
  return load_scenario(kCircle, extra);
}

// The board as the scenario describes it: the same controller, gains, geometry and motor.
hil::BoardEmulatorConfig board_for(const Scenario& s, hil::BoardMode mode) {
  hil::BoardEmulatorConfig c;
  c.mode = mode;
  c.controller = s.controller.choice;
  c.controller_params = s.controller.params;
  c.geometry = s.wheels.geometry;
  c.period_s = s.period_s;
  c.motor = s.motor;
  c.duration_s = 60.0;  // backstop: every run below ends long before
  return c;
}

std::vector<Override> hil_keys(const char* mode, int port, const char* pacing, double timeout_s,
                               double reply_timeout_s) {
  return {{"hil.mode", mode},
          {"hil.board_port", std::to_string(port)},
          {"hil.pacing", pacing},
          {"hil.timeout_s", std::to_string(timeout_s)},
          {"hil.reply_timeout_s", std::to_string(reply_timeout_s)}};
}

double metric(const RunResult& r, const std::string& key) {
  for (const auto& [k, v] : r.metrics)
    if (k == key) return v;
  ADD_FAILURE() << "no metric " << key;
  return std::nan("");
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p, std::string* header) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, *header);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::string field;
    std::stringstream ss(line);
    while (std::getline(ss, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();  // an empty last field
    rows.push_back(fields);
  }
  return rows;
}

fs::path out_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "trackbench_hil_run_tests" / name;
  fs::remove_all(d);
  return d;
}

RunOptions into(const fs::path& dir) {
  RunOptions o;
  o.out_dir = dir.string();
  return o;
}

void print_link(const char* what, const RunResult& r) {
  std::cout << what << ": rtt median " << metric(r, "hil_rtt_median_ms") << " ms, p99 "
            << metric(r, "hil_rtt_p99_ms") << " ms, max " << metric(r, "hil_rtt_max_ms")
            << " ms; jitter median " << metric(r, "hil_jitter_median_ms") << " ms, p99 "
            << metric(r, "hil_jitter_p99_ms") << " ms, max " << metric(r, "hil_jitter_max_ms")
            << " ms; stale ticks " << metric(r, "hil_stale_ticks") << ", lost "
            << metric(r, "hil_packets_lost") << " (" << metric(r, "hil_loss_pct")
            << " %), deadline misses " << metric(r, "hil_deadline_misses") << ", wall "
            << r.wall_time_s << " s\n";
}

const char* const kTracking[] = {"max_error_norm_m", "rms_error_m", "max_abs_ex_m", "max_abs_ey_m",
                                 "axis_max_norm_m", "max_heading_error_rad", "rms_heading_error_rad",
                                 "control_effort"};

// The wire carries the same IEEE doubles the controller would have seen and returned, the
// emulator runs the same controller code with the same gains and geometry, and the loop is
// lockstep: as long as no tick goes stale (an answer later than reply_timeout_s, which would make
// the loop hold the previous command), the run is the all-simulated run bit for bit. The long
// reply timeout (0.4 s) keeps a CI machine that starves the emulator thread from making a tick
// stale; the test checks that none did before it demands identical bytes.
TEST(HilRun, ControllerOnBoardReproducesTheAllSimulatedCircleBitForBit) {
  const Scenario sim_scenario = circle(10.0);
  const fs::path sim_dir = out_dir("sim");
  const RunResult sim = run_scenario(sim_scenario, into(sim_dir));
  ASSERT_EQ(sim.status, "completed");

  BoardThread board(board_for(sim_scenario, hil::BoardMode::kControllerOnBoard));
  const Scenario hil_scenario =
      circle(10.0, hil_keys("controller_on_board", board.port(), "none", 0.5, 0.4));
  const fs::path hil_dir = out_dir("controller_on_board");
  const RunResult hil = run_scenario(hil_scenario, into(hil_dir));
  print_link("controller_on_board, loopback, pacing none", hil);
  ASSERT_EQ(hil.status, "completed") << hil.message;
  ASSERT_EQ(metric(hil, "hil_stale_ticks"), 0.0);
  EXPECT_EQ(metric(hil, "hil_ticks"), 1000.0);

  EXPECT_EQ(read_text(hil_dir / "trajectory.csv"), read_text(sim_dir / "trajectory.csv"));
  for (const char* key : kTracking) EXPECT_EQ(metric(hil, key), metric(sim, key)) << key;
  const std::string json = read_text(hil_dir / "metrics.json");
  EXPECT_NE(json.find("\"hil_mode\": \"controller_on_board\""), std::string::npos);
  EXPECT_NE(json.find("\"hil_rtt_median_ms\""), std::string::npos);
}

// 10 % of the board's datagrams dropped and 0-2 ms extra delay on the rest. A dropped command
// makes the loop hold the previous one for one more 10 ms tick. The polar law's command changes
// slowly (gains of 0.1-0.4 1/s, v_r = 0.031 m/s): after the start transient the wheel command
// moves by a median 2.5e-3 rad/s per tick, so a held tick displaces the robot by about
// r * 2.5e-3 rad/s * 0.01 s = 1.5 um, and a hundred of them, mostly pulled back by the feedback,
// by micrometres. Measured: the RMS and maximum error differ from the all-simulated run
// by 6-7 um; the bound, 0.2 mm, is about 30 times that (the loss pattern, and so the residual,
// changes with the timing of the heartbeats between the commands). The watchdog is 0.5 s here: at 50 ms a run of 5 consecutive losses (p = 1e-5
// per tick at 10 % loss) trips it, which is a fact about the link, not about this code.
TEST(HilRun, TenPercentLossAndJitterStillCompletesAndReportsTheLoss) {
  const Scenario sim_scenario = circle(10.0);
  const RunResult sim = run_scenario(sim_scenario, RunOptions{});

  hil::BoardEmulatorConfig c = board_for(sim_scenario, hil::BoardMode::kControllerOnBoard);
  c.faults.loss_fraction = 0.10;
  c.faults.jitter_s = 0.002;
  c.seed = 7;
  BoardThread board(c);
  const Scenario hil_scenario =
      circle(10.0, hil_keys("controller_on_board", board.port(), "none", 0.5, 0.008));
  const fs::path dir = out_dir("lossy");
  const RunResult hil = run_scenario(hil_scenario, into(dir));
  const hil::BoardSummary summary = board.stop();
  print_link("controller_on_board, 10 % loss, 2 ms jitter", hil);
  ASSERT_EQ(hil.status, "completed") << hil.message;
  std::cout << "rms error " << metric(hil, "rms_error_m") << " m (all simulated "
            << metric(sim, "rms_error_m") << " m), max " << metric(hil, "max_error_norm_m")
            << " m (" << metric(sim, "max_error_norm_m") << " m)\n";

  // About 1000 commands and 20 heartbeats: binomial sd of the loss share is sqrt(0.1 0.9 / 1020)
  // = 0.94 %, so [6, 14] % is four sigma either side.
  EXPECT_NEAR(metric(hil, "hil_loss_pct"), 10.0, 4.0);
  // Every drop the injector made shows as a sequence gap, except those after the last datagram
  // the bridge accepted (a gap is seen only when a newer datagram arrives) and before the ARM.
  EXPECT_NEAR(metric(hil, "hil_packets_lost"), static_cast<double>(summary.injected.dropped), 5.0);
  EXPECT_GT(metric(hil, "hil_stale_ticks"), 50.0);
  EXPECT_EQ(metric(hil, "hil_faults"), 0.0);
  EXPECT_NEAR(metric(hil, "rms_error_m"), metric(sim, "rms_error_m"), 2e-4);
  EXPECT_NEAR(metric(hil, "max_error_norm_m"), metric(sim, "max_error_norm_m"), 2e-4);
  const std::string json = read_text(dir / "metrics.json");
  EXPECT_NE(json.find("\"hil_packets_lost\""), std::string::npos);
}

// The emulator goes silent for good 1 s after it starts; the testbed runs at the wall clock with
// the default 50 ms watchdog. The last fresh command is the last row whose wheel commands differ
// from the row before (the polar law's command changes every tick; between fresh commands the
// loop holds the last one), and the row where the commands are zero must come at most 5 ticks
// (50 ms) after it. The run ends there with status "fault", writes its outputs, and says why.
TEST(HilRun, BoardThatStopsAnsweringStopsTheWheelsWithin50msAndEndsTheRunWithAFault) {
  const Scenario base = circle(5.0);
  hil::BoardEmulatorConfig c = board_for(base, hil::BoardMode::kControllerOnBoard);
  c.faults.stop_after_s = 1.0;
  BoardThread board(c);
  const Scenario s = circle(5.0, hil_keys("controller_on_board", board.port(), "wall_clock", 0.05, 0.008));
  const fs::path dir = out_dir("board_stops");
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = run_scenario(s, into(dir));
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print_link("controller_on_board, board stops after 1 s", r);
  std::cout << "fault message: " << r.message << "\n";

  ASSERT_EQ(r.status, "fault");
  EXPECT_NE(r.message.find("watchdog"), std::string::npos) << r.message;
  EXPECT_LT(wall_s, 3.0);  // ended at the fault (about 1.05 s), not at the scenario's 5 s
  EXPECT_EQ(metric(r, "hil_faults"), 1.0);
  EXPECT_EQ(metric(r, "hil_fault_latched"), 1.0);
  // Wall clock: the watchdog trips at the last valid packet + 50 ms, plus the scheduler's
  // wake-up latency (well under 10 ms on an idle machine; 20 ms leaves room for a busy CI).
  EXPECT_GE(metric(r, "hil_stop_latency_last_ms"), 50.0);
  EXPECT_LE(metric(r, "hil_stop_latency_last_ms"), 70.0);

  std::string header;
  const auto rows = read_csv(dir / "trajectory.csv", &header);
  ASSERT_GT(rows.size(), 50u);
  const auto wl = [&](size_t i) { return std::stod(rows[i][11]); };
  const auto wr = [&](size_t i) { return std::stod(rows[i][12]); };
  const auto t = [&](size_t i) { return std::stod(rows[i][0]); };
  const size_t last = rows.size() - 1;
  EXPECT_EQ(wl(last), 0.0);
  EXPECT_EQ(wr(last), 0.0);
  size_t last_fresh = 0;
  for (size_t i = 1; i < last; ++i)
    if (wl(i) != wl(i - 1) || wr(i) != wr(i - 1)) last_fresh = i;
  EXPECT_GT(t(last_fresh), 0.5);  // the board answered for most of its first second
  EXPECT_LE(t(last) - t(last_fresh), 0.05 + 1e-9);
  for (size_t i = 0; i < last; ++i) EXPECT_FALSE(wl(i) == 0.0 && wr(i) == 0.0) << "row " << i;

  const std::string json = read_text(dir / "metrics.json");
  EXPECT_NE(json.find("\"status\": \"fault\""), std::string::npos);
  EXPECT_NE(json.find("\"message\": \"hil: watchdog"), std::string::npos);
  EXPECT_NE(json.find("\"hil_fault_latched\": 1"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "scenario.resolved.yaml"));
}

// The testbed's polar controller and LQR servo drive the emulator's robot (the paper's motor
// model and unicycle kinematics on the board's own 10 ms clock), paced to the wall clock as a
// real robot would be. The emulator's odometry starts at (0, 0, 0); the testbed places it at the
// scenario's initial pose (1, 0, 0). The emulator's plant is the motor model Bullet is driven by,
// without the rigid bodies (wheel-ground contact, caster), and it applies each command at its
// own next 10 ms step, up to a period after the testbed sent it. Measured over 3 s: RMS error
// 2-33 um from the Bullet run's, varying with the phase between the two clocks; the bound, 1 mm,
// is about 30 times the worst seen, for a loaded machine that holds a few more readings.
TEST(HilRun, PlantOnBoardDrivesTheEmulatedRobotAndLogsTheSameColumns) {
  const Scenario base = circle(3.0);
  const RunResult sim = run_scenario(base, RunOptions{});
  BoardThread board(board_for(base, hil::BoardMode::kPlantOnBoard));
  const Scenario s = circle(3.0, hil_keys("plant_on_board", board.port(), "wall_clock", 0.5, 0.008));
  const fs::path dir = out_dir("plant_on_board");
  const RunResult r = run_scenario(s, into(dir));
  print_link("plant_on_board, loopback, wall clock", r);
  ASSERT_EQ(r.status, "completed") << r.message;
  std::cout << "rms error " << metric(r, "rms_error_m") << " m (Bullet " << metric(sim, "rms_error_m")
            << " m), final (" << metric(r, "final_x_m") << ", " << metric(r, "final_y_m") << ") vs ("
            << metric(sim, "final_x_m") << ", " << metric(sim, "final_y_m") << ")\n";

  std::string header;
  const auto rows = read_csv(dir / "trajectory.csv", &header);
  EXPECT_EQ(header + "\n", trajectory_csv_header());
  ASSERT_EQ(rows.size(), 300u);
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 23u);
    EXPECT_FALSE(row[1].empty());  // the emulator has odometry: pose columns are filled
  }
  EXPECT_NEAR(std::stod(rows[0][1]), 1.0, 1e-9);  // the first reading is the initial pose
  EXPECT_NEAR(metric(r, "rms_error_m"), metric(sim, "rms_error_m"), 1e-3);
  EXPECT_EQ(metric(r, "physics_steps"), 0.0);
  EXPECT_EQ(metric(r, "hil_ticks_without_pose"), 0.0);
}

// A board without odometry: the controller runs on the testbed's dead reckoning, but the log's
// pose and error columns stay empty (nothing measured them) and metrics.json counts the ticks.
TEST(HilRun, PlantWithoutOdometryLeavesThePoseColumnsBlank) {
  const Scenario base = circle(1.0);
  hil::BoardEmulatorConfig c = board_for(base, hil::BoardMode::kPlantOnBoard);
  c.odometry = false;
  BoardThread board(c);
  const Scenario s = circle(1.0, hil_keys("plant_on_board", board.port(), "none", 0.5, 0.008));
  const fs::path dir = out_dir("no_odometry");
  const RunResult r = run_scenario(s, into(dir));
  ASSERT_EQ(r.status, "completed") << r.message;
  std::string header;
  const auto rows = read_csv(dir / "trajectory.csv", &header);
  ASSERT_EQ(rows.size(), 100u);
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 23u);
    for (size_t i : {1u, 2u, 3u, 17u, 18u, 19u, 20u}) EXPECT_TRUE(row[i].empty()) << i;
    EXPECT_FALSE(row[4].empty());  // the reference is still there
  }
  EXPECT_EQ(metric(r, "hil_ticks_without_pose"), 100.0);
}

// Nobody answers on the board's port: arm() gives up after hil.arm_timeout_s and the run ends
// at once with status "fault", a message naming the board, and nothing written.
TEST(HilRun, BoardThatNeverAcknowledgesArmEndsTheRunWithAFaultAndWritesNothing) {
  hil::UdpSocket silent(hil::Endpoint{0x7F000001u, 0});  // bound, never read
  std::vector<Override> keys = hil_keys("controller_on_board", silent.local_endpoint().port, "none", 0.05, 0.008);
  keys.push_back({"hil.arm_timeout_s", "0.3"});
  const Scenario s = circle(1.0, keys);
  const fs::path dir = out_dir("no_board");
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = run_scenario(s, into(dir));
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, "fault");
  EXPECT_NE(r.message.find("did not acknowledge ARM"), std::string::npos) << r.message;
  EXPECT_LT(wall_s, 1.5);
  EXPECT_EQ(r.ticks, 0);
  EXPECT_FALSE(fs::exists(dir / "metrics.json"));
  EXPECT_FALSE(fs::exists(dir / "trajectory.csv"));
}

// Hand calculation: the board's odometry started at origin (2, 1, pi/2) and now reads
// (2, 2, pi/2): 1 m forward in its own frame. Placed at start (1, 0, 0) that is (2, 0, 0).
TEST(RemotePlant, RebasesTheBoardsOdometryOntoTheScenariosInitialPose) {
  const Pose2 p = hil::rebase_pose({1.0, 0.0, 0.0}, {2.0, 1.0, M_PI / 2}, {2.0, 2.0, M_PI / 2});
  EXPECT_NEAR(p.x, 2.0, 1e-12);
  EXPECT_NEAR(p.y, 0.0, 1e-12);
  EXPECT_NEAR(p.theta, 0.0, 1e-12);
}

// 2048 counts per revolution: from 2^31 - 10 to -2^31 + 502 across the wrap is +512 counts,
// a quarter turn (pi / 2 rad).
TEST(RemotePlant, CountsAcrossTheCounterWrapGiveTheShortDifference) {
  EXPECT_NEAR(hil::counts_to_angle_rad(2147483647 - 9, -2147483647 - 1 + 502, 2048), M_PI / 2, 1e-12);
  EXPECT_NEAR(hil::counts_to_angle_rad(100, -412, 2048), -M_PI / 2, 1e-12);
}

}  // namespace
}  // namespace trackbench
