// The bridge against the board emulator running in a thread, over 127.0.0.1 with ports chosen
// by the kernel (no fixed ports). Each test is bounded: a fixed number of 10 ms ticks, and the
// emulator's own duration as a backstop.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <thread>

#include "controllers/controller.h"
#include "core/kinematics.h"
#include "hil/board_emulator.h"
#include "hil/bridge.h"

namespace trackbench::hil {
namespace {

// Runs a BoardEmulator in a thread for the lifetime of the object.
class BoardThread {
 public:
  explicit BoardThread(BoardEmulatorConfig c) : board_(std::move(c)) {
    thread_ = std::thread([this] { summary_ = board_.run(); });
  }
  ~BoardThread() { stop(); }
  const BoardSummary& stop() {
    board_.request_stop();
    if (thread_.joinable()) thread_.join();
    return summary_;
  }
  Endpoint endpoint() const { return board_.local_endpoint(); }

 private:
  BoardEmulator board_;
  BoardSummary summary_;
  std::thread thread_;
};

// open_loop with a constant twist (0.1 m/s, 0.2 rad/s): every answer is known in advance.
// Inverse kinematics (eqs 16, 17), r = 0.06, b = 0.275:
//   left = (0.1 - 0.275 * 0.2) / 0.06 = 0.75 rad/s,  right = (0.1 + 0.055) / 0.06 = 2.5833 rad/s.
BoardEmulatorConfig controller_board() {
  BoardEmulatorConfig c;
  c.mode = BoardMode::kControllerOnBoard;
  c.controller = "open_loop";
  ParamSet p = defaults_of(find_controller("open_loop")->params);
  p.set("schedule", NumberMatrix{{0.0, 0.1, 0.2}});
  c.controller_params = p;
  c.duration_s = 20.0;
  return c;
}

BridgeConfig bridge_to(const Endpoint& board, HilMode mode) {
  BridgeConfig c;
  c.mode = mode;
  c.board = board;
  c.pacing = Pacing::kWallClock;
  return c;
}

// Tests that are not about the 50 ms watchdog run with a 0.5 s one: a CI machine with both
// cores busy can starve the emulator thread for tens of milliseconds, which would trip the
// default watchdog and test the machine instead of the code.
BridgeConfig tolerant_bridge_to(const Endpoint& board, HilMode mode) {
  BridgeConfig c = bridge_to(board, mode);
  c.timeout_s = 0.5;
  return c;
}

StateMessage state_at(int k) {
  StateMessage s;
  s.t_s = 0.01 * k;
  s.reference = {std::cos(0.01 * k), std::sin(0.01 * k), 0.01 * k};
  s.reference_twist = {0.031, 0.031};
  return s;
}

void print_link(const char* what, const LinkStats& s) {
  std::cout << what << ": rtt median " << s.rtt_s.median * 1e3 << " ms, p99 " << s.rtt_s.p99 * 1e3
            << " ms, max " << s.rtt_s.max * 1e3 << " ms; jitter median " << s.jitter_s.median * 1e3
            << " ms, p99 " << s.jitter_s.p99 * 1e3 << " ms, max " << s.jitter_s.max * 1e3
            << " ms; lost " << s.lost << "/" << s.lost + s.packets_accepted << ", stale ticks "
            << s.stale_ticks << ", deadline misses " << s.deadline_misses << ", faults "
            << s.faults << ", stop latency " << s.max_stop_latency_s * 1e3 << " ms\n";
}

TEST(HilLoopback, ControllerOnBoardAnswersEveryTickOfAThreeSecondRun) {
  BoardThread board(controller_board());
  BoardBridge bridge(tolerant_bridge_to(board.endpoint(), HilMode::kControllerOnBoard));
  const auto armed = bridge.arm();
  ASSERT_TRUE(armed.ok) << armed.message;
  int fresh = 0;
  for (int k = 0; k < 300; ++k) {
    const ControllerTick t = bridge.exchange(state_at(k));
    ASSERT_FALSE(t.safe_stop) << "tick " << k;
    if (!t.fresh) continue;
    ++fresh;
    EXPECT_NEAR(t.command.left, 0.75, 1e-12);
    EXPECT_NEAR(t.command.right, 0.155 / 0.06, 1e-12);
  }
  bridge.disarm();
  const LinkStats s = bridge.stats();
  print_link("loopback, no faults", s);
  // Loopback loses nothing; a tick goes stale only when the scheduler delays an answer past
  // the 8 ms reply window (seen on a 2-core machine at load average 6: a few in 300).
  EXPECT_GE(fresh, 285);
  EXPECT_EQ(s.lost, 0u);
  EXPECT_EQ(s.malformed, 0u);
  EXPECT_EQ(s.faults, 0u);
  EXPECT_GE(s.rtt_s.count, 285u);
  EXPECT_LT(s.rtt_s.median, 0.002);  // loopback is tens of microseconds; 2 ms is generous
  const BoardSummary b = board.stop();
  EXPECT_EQ(b.states, 300u);
  EXPECT_EQ(b.arms, 1u);
  EXPECT_EQ(b.disarms, 1u);
}

// The wire carries every number as an IEEE double, so the board's controller sees exactly the
// observation the simulation would have given it: without loss, a HIL run is the simulated run
// to the last bit. This pins that, closed loop, on a kinematic robot and a slow circle.
TEST(HilLoopback, PolarOnTheBoardDrivesTheRobotExactlyLikePolarInProcess) {
  const ControllerEntry* polar = find_controller("polar");
  if (polar == nullptr) GTEST_SKIP() << "controller 'polar' not registered yet";
  const DiffDriveGeometry geometry;
  const double w = 2.0 * M_PI / 200.0;  // the paper-like slow circle: r = 1 m, 200 s period
  const auto reference = [&](int k, StateMessage& s) {
    const double t = 0.01 * k;
    s.t_s = t;
    s.reference = {std::cos(w * t), std::sin(w * t), wrap_angle(w * t + M_PI / 2)};
    s.reference_twist = {w, w};
  };
  const int n = 200;

  // In process.
  ControllerSetup setup;
  auto local = polar->create(defaults_of(polar->params), setup);
  Pose2 pose{1.0, -0.05, M_PI / 2};
  std::vector<Pose2> expected;
  for (int k = 0; k < n; ++k) {
    StateMessage s;
    reference(k, s);
    Observation obs;
    obs.t = s.t_s;
    obs.pose = pose;
    obs.reference = {s.t_s, s.reference, s.reference_twist};
    obs.preview = obs.reference;
    if (k == 0) local->reset(obs);
    const Command c = local->step(obs);
    const WheelSpeeds ws = c.kind == Command::Kind::kTwist ? inverse_kinematics(geometry, c.twist) : c.wheels;
    pose = integrate_unicycle(pose, forward_kinematics(geometry, ws), 0.01);
    expected.push_back(pose);
  }

  // On the board.
  BoardEmulatorConfig bc;
  bc.controller = "polar";
  bc.duration_s = 20.0;
  BoardThread board(bc);
  BridgeConfig c = bridge_to(board.endpoint(), HilMode::kControllerOnBoard);
  c.pacing = Pacing::kNone;  // lockstep is what makes it exact; pacing only changes wall time
  c.reply_timeout_s = 0.040;  // a loaded machine must not make a tick stale
  BoardBridge bridge(c);
  ASSERT_TRUE(bridge.arm().ok);
  pose = Pose2{1.0, -0.05, M_PI / 2};
  for (int k = 0; k < n; ++k) {
    StateMessage s;
    reference(k, s);
    s.pose = pose;
    const ControllerTick t = bridge.exchange(s);
    ASSERT_TRUE(t.fresh && !t.safe_stop) << "tick " << k;
    pose = integrate_unicycle(pose, forward_kinematics(geometry, {t.command.left, t.command.right}), 0.01);
    ASSERT_EQ(pose.x, expected[static_cast<std::size_t>(k)].x) << "tick " << k;
    ASSERT_EQ(pose.y, expected[static_cast<std::size_t>(k)].y) << "tick " << k;
    ASSERT_EQ(pose.theta, expected[static_cast<std::size_t>(k)].theta) << "tick " << k;
  }
}

TEST(HilLoopback, TenPercentLossAndTwoMsJitterCompleteAndReportTheLoss) {
  BoardEmulatorConfig c = controller_board();
  c.faults.loss_fraction = 0.10;
  c.faults.jitter_s = 0.002;
  c.seed = 7;
  BoardThread board(c);
  BridgeConfig bc = bridge_to(board.endpoint(), HilMode::kControllerOnBoard);
  bc.timeout_s = 0.2;  // 20 lost answers in a row: never at 10 % loss, rare even under CPU load
  BoardBridge bridge(bc);
  ASSERT_TRUE(bridge.arm().ok);  // ARM is resent every 100 ms, so a lost ACK only delays it
  for (int k = 0; k < 400; ++k) bridge.exchange(state_at(k));
  const LinkStats s = bridge.stats();
  print_link("loopback, 10 % loss, 2 ms jitter", s);
  const double expected = static_cast<double>(s.lost + s.packets_accepted);
  const double loss = static_cast<double>(s.lost) / expected;
  // ~440 datagrams (400 commands, 40 heartbeats, the ACK): sd of the loss fraction
  // sqrt(0.09 / 440) = 1.4 points; 4 points is about 3 sd.
  EXPECT_NEAR(loss, 0.10, 0.04);
  EXPECT_EQ(s.faults, 0u);
  EXPECT_FALSE(bridge.fault_latched());
  // The injected delay is uniform in [0, 2] ms, median 1 ms, on top of ~0.1 ms of loopback:
  // the measured median shows it. (No bound on the maximum: on a loaded CI machine the
  // scheduler alone adds several milliseconds now and then.)
  EXPECT_GT(s.rtt_s.median, 0.0005);
  EXPECT_LT(s.rtt_s.median, 0.003);
}

TEST(HilLoopback, WhenTheBoardStopsTheCommandsAreZeroWithinTheTimeoutAndTheFaultLatches) {
  BoardEmulatorConfig c = controller_board();
  c.faults.stop_after_s = 0.6;  // the board goes silent 0.6 s into its run
  BoardThread board(c);
  BoardBridge bridge(bridge_to(board.endpoint(), HilMode::kControllerOnBoard));
  ASSERT_TRUE(bridge.arm().ok);
  int last_fresh = -1, first_stop = -1;
  for (int k = 0; k < 150; ++k) {
    const ControllerTick t = bridge.exchange(state_at(k));
    if (t.fresh && !t.safe_stop) last_fresh = k;
    if (t.safe_stop && first_stop < 0) first_stop = k;
    if (first_stop >= 0) {
      ASSERT_TRUE(t.safe_stop) << "tick " << k << ": the latch let go";
      ASSERT_EQ(t.command.left, 0.0);
      ASSERT_EQ(t.command.right, 0.0);
    }
  }
  const LinkStats s = bridge.stats();
  print_link("board stops", s);
  ASSERT_GE(last_fresh, 0);
  ASSERT_GT(first_stop, last_fresh);
  // In simulated time: the last command was applied at tick last_fresh; zero from 5 ticks
  // (50 ms) later at the latest.
  EXPECT_LE(first_stop - last_fresh, 5);
  // In wall time: the watchdog trips at last valid + 50 ms; the wait is cut at that instant,
  // so only the wake-up latency of ppoll adds (0.1-0.2 ms measured here; up to ~10 ms when
  // both cores are busy with other work).
  EXPECT_GE(s.last_stop_latency_s, 0.050);
  EXPECT_LT(s.last_stop_latency_s, 0.050 + 0.020);
  EXPECT_EQ(s.faults, 1u);
  EXPECT_TRUE(s.fault_latched);
  EXPECT_TRUE(bridge.fault_latched());
}

// Issue 13, item 1: the watchdog starts with the first exchange, not at the ACK. 300 ms pass
// between arm() and the first tick (a world built on a busy machine); with a 150 ms watchdog
// that used to be a fault at t = 0. Now the first tick gets its answer and nothing trips, on
// either side (the board's own watchdog also starts with the first command). 150 ms, not the
// default 50: this VM can freeze for ~100 ms when both cores are busy (steal time), which must
// not trip the watchdog during the exchanges themselves.
BridgeConfig watchdog_150ms_to(const Endpoint& board, HilMode mode) {
  BridgeConfig c = bridge_to(board, mode);
  c.timeout_s = 0.15;
  return c;
}

TEST(HilLoopback, TheWatchdogStartsWithTheFirstExchangeNotAtTheAck) {
  BoardThread board(controller_board());
  BoardBridge bridge(watchdog_150ms_to(board.endpoint(), HilMode::kControllerOnBoard));
  ASSERT_TRUE(bridge.arm().ok);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the slow build it stands for
  const ControllerTick t = bridge.exchange(state_at(0));
  EXPECT_FALSE(t.safe_stop);
  EXPECT_EQ(bridge.stats().faults, 0u);
}

TEST(HilLoopback, ThePlantBoardsWatchdogStartsWithTheFirstCommandNotAtTheArm) {
  BoardEmulatorConfig c;
  c.mode = BoardMode::kPlantOnBoard;
  c.duration_s = 10.0;
  BoardThread board(c);
  BoardBridge bridge(watchdog_150ms_to(board.endpoint(), HilMode::kPlantOnBoard));  // both sides
  ASSERT_TRUE(bridge.arm().ok);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  PlantTick t;
  for (int k = 0; k < 5; ++k) t = bridge.exchange(WheelCommandMessage{0, CommandKind::kMotorInputs, 1.0, 1.0});
  EXPECT_FALSE(t.safe_stop);
  const BoardSummary b = board.stop();
  EXPECT_EQ(b.link.faults, 0u);
}

TEST(HilLoopback, AStalledBoardThatComesBackStaysStoppedUntilReArmed) {
  BoardEmulatorConfig c = controller_board();
  c.faults.stall_after_s = 0.4;
  c.faults.stall_duration_s = 0.2;
  BoardThread board(c);
  BridgeConfig bc = bridge_to(board.endpoint(), HilMode::kControllerOnBoard);
  bc.timeout_s = 0.1;  // shorter than the 0.2 s stall, longer than a scheduling hiccup
  BoardBridge bridge(bc);
  ASSERT_TRUE(bridge.arm().ok);
  int fresh_while_latched = 0;
  for (int k = 0; k < 100; ++k) {  // 1 s: through the stall and 0.4 s past it
    const ControllerTick t = bridge.exchange(state_at(k));
    if (t.safe_stop && t.fresh) ++fresh_while_latched;
    if (k == 99) {
      EXPECT_TRUE(t.safe_stop);
      EXPECT_EQ(t.command.left, 0.0);
    }
  }
  EXPECT_GT(fresh_while_latched, 20);  // the board answered again, and was not obeyed
  const auto rearm = bridge.arm();
  ASSERT_TRUE(rearm.ok) << rearm.message;
  ControllerTick t;
  for (int k = 100; k < 110; ++k) t = bridge.exchange(state_at(k));
  EXPECT_FALSE(t.safe_stop);
  EXPECT_NEAR(t.command.left, 0.75, 1e-12);
  EXPECT_EQ(bridge.stats().faults, 1u);
}

TEST(HilLoopback, ARestartedTestbedCanArmTheBoardAgain) {
  BoardThread board(controller_board());
  Endpoint testbed;
  {
    BoardBridge first(tolerant_bridge_to(board.endpoint(), HilMode::kControllerOnBoard));
    testbed = first.local_endpoint();
    ASSERT_TRUE(first.arm().ok);
    for (int k = 0; k < 20; ++k) first.exchange(state_at(k));
  }
  // Same address and port, sequence numbers from 1 again: the ARM starts a new sequence.
  BridgeConfig c = tolerant_bridge_to(board.endpoint(), HilMode::kControllerOnBoard);
  c.bind = testbed;
  BoardBridge second(c);
  const auto armed = second.arm();
  ASSERT_TRUE(armed.ok) << armed.message;
  ControllerTick t;
  for (int k = 0; k < 5; ++k) t = second.exchange(state_at(k));
  EXPECT_TRUE(t.fresh);
  EXPECT_FALSE(t.safe_stop);
}

TEST(HilLoopback, ARefusesABoardOfAnotherProtocolVersion) {
  UdpSocket fake(Endpoint{0x7F000001u, 0});
  std::thread board([&] {
    std::array<std::uint8_t, 256> buf{};
    const auto r = fake.receive_until(buf.data(), buf.size(),
                                      UdpSocket::Clock::now() + std::chrono::seconds(2));
    if (r.status != UdpSocket::Status::kDatagram) return;
    // A well-formed answer, except that it speaks version 1 (a board that predates session keys
    // answering the HELLO).
    Datagram d = encode(1, 0.0, AckMessage{MessageType::kArm, 1, 1, AckResult::kAccepted});
    d.bytes[5] = 1;
    const std::uint32_t crc = crc32_of(d.data(), d.size - 4);
    for (std::size_t i = 0; i < 4; ++i) d.bytes[d.size - 4 + i] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
    fake.send_to(r.from, d.data(), d.size);
  });
  BoardBridge bridge(bridge_to(fake.local_endpoint(), HilMode::kControllerOnBoard));
  const auto armed = bridge.arm();
  board.join();
  EXPECT_FALSE(armed.ok);
  EXPECT_NE(armed.message.find("protocol version 1"), std::string::npos) << armed.message;
  EXPECT_EQ(bridge.stats().version_mismatch, 1u);
  EXPECT_TRUE(bridge.safe_stop());
}

TEST(HilLoopback, ArmTimesOutCleanlyWhenNoBoardAnswers) {
  UdpSocket silent(Endpoint{0x7F000001u, 0});  // bound, never answers
  BridgeConfig c = bridge_to(silent.local_endpoint(), HilMode::kControllerOnBoard);
  c.arm_timeout_s = 0.3;
  BoardBridge bridge(c);
  const auto start = std::chrono::steady_clock::now();
  const auto armed = bridge.arm();
  EXPECT_FALSE(armed.ok);
  EXPECT_NE(armed.message.find("did not acknowledge ARM"), std::string::npos) << armed.message;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(600));
  // And the loop that ignores it gets zero commands, not a hang.
  const ControllerTick t = bridge.exchange(state_at(0));
  EXPECT_TRUE(t.safe_stop);
  EXPECT_EQ(t.command.left, 0.0);
}

TEST(HilLoopback, PlantOnBoardFollowsMotorInputsAndStopsItselfWhenCommandsStop) {
  BoardEmulatorConfig c;
  c.mode = BoardMode::kPlantOnBoard;
  c.duration_s = 20.0;
  c.session_timeout_s = 5.0;  // the 1.2 s silence below must trip the watchdog, not end the session
  BoardThread board(c);
  // 0.5 s watchdogs on both sides (the ARM hands the testbed's timeout to the board).
  BoardBridge bridge(tolerant_bridge_to(board.endpoint(), HilMode::kPlantOnBoard));
  ASSERT_TRUE(bridge.arm().ok);
  PlantTick t;
  int fresh = 0;
  for (int k = 0; k < 150; ++k) {
    t = bridge.exchange(WheelCommandMessage{0, CommandKind::kMotorInputs, 5.0, 5.0});
    fresh += t.fresh;
  }
  ASSERT_TRUE(t.encoder);
  EXPECT_GE(fresh, 130);  // the board runs on its own clock: a tick may fall between readings
  // The paper's motor has unit DC gain and settles in about 0.9 s: after 1.5 s at u = 5 rad/s
  // the wheels turn at 5 rad/s within 10 %; the robot drove straight at r * 5 = 0.3 m/s for
  // roughly 1.4 s (the step response overshoots, so allow wide bounds).
  EXPECT_NEAR(t.encoder->speeds.left, 5.0, 0.5);
  EXPECT_NEAR(t.encoder->speeds.right, 5.0, 0.5);
  ASSERT_TRUE(t.encoder->has_odometry());
  EXPECT_GT(t.encoder->odometry.x, 0.3);
  EXPECT_LT(t.encoder->odometry.x, 0.6);
  EXPECT_NEAR(t.encoder->odometry.y, 0.0, 1e-9);
  EXPECT_GT(t.encoder->left_counts, 0);
  // The testbed goes quiet for 1.2 s: the board's 0.5 s watchdog stops the motors and latches.
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  for (int k = 0; k < 5; ++k)
    t = bridge.exchange(WheelCommandMessage{0, CommandKind::kMotorInputs, 5.0, 5.0});
  ASSERT_TRUE(t.encoder);
  // Tripped 0.5 s into the silence: 0.7 s of zero input, poles at |z| = 0.958 per 10 ms, so
  // the envelope is 5 * 0.958^70 = 0.25 rad/s. Had the latch let the resumed commands (5 rad/s)
  // through, the wheels would be back above 4 rad/s within 40 ms (80 % overshoot).
  EXPECT_LT(std::abs(t.encoder->speeds.left), 0.5);
  const BoardSummary b = board.stop();
  EXPECT_EQ(b.link.faults, 1u);
  EXPECT_TRUE(b.link.fault_latched);
}

TEST(HilLoopback, PlantWithoutOdometrySendsNone) {
  BoardEmulatorConfig c;
  c.mode = BoardMode::kPlantOnBoard;
  c.odometry = false;
  c.duration_s = 10.0;
  BoardThread board(c);
  BoardBridge bridge(tolerant_bridge_to(board.endpoint(), HilMode::kPlantOnBoard));
  ASSERT_TRUE(bridge.arm().ok);
  PlantTick t;
  for (int k = 0; k < 10; ++k) t = bridge.exchange(WheelCommandMessage{});
  ASSERT_TRUE(t.encoder);
  EXPECT_FALSE(t.encoder->has_odometry());
}

TEST(HilParams, DefaultsGiveALoopbackConfig) {
  const ParamSet p = defaults_of(hil_param_specs());
  EXPECT_EQ(p.string("mode"), "off");
  EXPECT_EQ(hil_param_check()(p), "");
  const BridgeConfig c = bridge_config(p, 0.01);
  EXPECT_EQ(to_string(c.bind), "127.0.0.1:0");
  EXPECT_EQ(c.timeout_s, 0.05);
  EXPECT_EQ(c.pacing, Pacing::kWallClock);
}

TEST(HilParams, RejectsAnAddressThatIsNotIpv4) {
  ParamSet p = defaults_of(hil_param_specs());
  p.set("board_address", std::string("myrio.local"));
  EXPECT_EQ(hil_param_check()(p).rfind("board_address:", 0), 0u) << hil_param_check()(p);
  EXPECT_THROW(bridge_config(p, 0.01), std::invalid_argument);
  EXPECT_FALSE(parse_endpoint("1.2.3", 1));
  EXPECT_FALSE(parse_endpoint("1.2.3.256", 1));
  EXPECT_FALSE(parse_endpoint("1.2.3.4", 70000));
  EXPECT_EQ(to_string(*parse_endpoint("localhost", 5)), "127.0.0.1:5");
}

TEST(HilParams, RejectsAReplyTimeoutLongerThanTheWatchdog) {
  ParamSet p = defaults_of(hil_param_specs());
  p.set("reply_timeout_s", 0.1);
  EXPECT_EQ(hil_param_check()(p).rfind("reply_timeout_s:", 0), 0u);
}

}  // namespace
}  // namespace trackbench::hil
