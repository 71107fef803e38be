// The HIL link through the command line, where a user meets it: build/hil/trackbench-board-emu
// and build/apps/trackbench run the README's HIL scenarios, each in its own process, over
// 127.0.0.1 with the emulator on a port the kernel chooses (--port 0, read from what it prints).
// The tests wait on what the programs print ("session ... armed"), not on sleeps, and each run
// is a second or less of the paper's circle.
//
// Watchdogs: this 2-vCPU VM freezes for about 100 ms (steal time; measured with a 2 ms sleep
// loop: 100-118 ms stalls, about one in 5 s) whenever both vCPUs are busy, as when another
// engineer builds. A 50 ms watchdog on the wall clock then trips whatever the code does, so the
// tests that are not about the watchdog run with a 0.5 s one (kTolerant), as hil_run_test does.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <sys/socket.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "hil/auth.h"
#include "hil/protocol.h"
#include "hil/udp_socket.h"
#include "cli_process.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using testing::Process;

using trackbench::testing::kSource;
const std::string kControllerOnBoard = kSource + "/scenarios/hil/circle_polar_controller_on_board.yaml";
const std::string kPlantOnBoard = kSource + "/scenarios/hil/circle_plant_on_board.yaml";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "trackbench_hil_cli_tests" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A number from metrics.json ("key": value); NaN when the key is missing or null.
double json_number(const std::string& json, const std::string& key) {
  const std::size_t at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return std::nan("");
  try {
    return std::stod(json.substr(at + key.size() + 4));
  } catch (const std::exception&) {
    return std::nan("");
  }
}

// The emulator, started as the README starts it but on a port of the kernel's choosing.
class Board {
 public:
  explicit Board(const std::string& mode, std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{trackbench::testing::built(BOARD_EMU_EXE), "--mode", mode, "--port", "0", "--duration", "60"};
    if (mode == "controller_on_board") {
      argv.push_back("--controller");
      argv.push_back("polar");
    }
    argv.insert(argv.end(), extra.begin(), extra.end());
    process_ = std::make_unique<Process>(argv);
    const std::string line = process_->wait_for_line("listening on", milliseconds(10000));
    const std::size_t colon = line.rfind(':');
    if (colon != std::string::npos) port_ = std::stoi(line.substr(colon + 1));
  }
  ~Board() {
    if (process_) process_->signal(SIGTERM);
  }
  int port() const { return port_; }
  hil::Endpoint endpoint() const { return {0x7F000001u, static_cast<std::uint16_t>(port_)}; }
  Process& process() { return *process_; }
  // Stops the emulator as Ctrl-C would and returns everything it printed, the summary last.
  std::string finish() {
    process_->signal(SIGTERM);
    process_->wait(milliseconds(10000));
    return process_->output();
  }

 private:
  std::unique_ptr<Process> process_;
  int port_ = 0;
};

const char* const kTolerant = "hil.timeout_s=0.5";

// `trackbench run SCENARIO --out DIR -q --set board_port --set duration_s ...` as a process.
std::unique_ptr<Process> start_run(const std::string& scenario, const fs::path& out, int board_port,
                                   double duration_s, std::vector<std::string> sets = {}) {
  std::vector<std::string> argv{trackbench::testing::built(TRACKBENCH_EXE), "run", scenario, "--out", out.string(), "--quiet",
                                "--set", "hil.board_port=" + std::to_string(board_port),
                                "--set", "duration_s=" + std::to_string(duration_s)};
  for (const auto& s : sets) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  return std::make_unique<Process>(argv);
}

int run(const std::string& scenario, const fs::path& out, int board_port, double duration_s,
        std::vector<std::string> sets = {}, std::string* output = nullptr) {
  auto p = start_run(scenario, out, board_port, duration_s, std::move(sets));
  const int code = p->wait(milliseconds(60000));
  if (output) *output = p->output();
  return code;
}

// A UDP port free at the time of the call, for a testbed a hostile sender must aim at.
int free_udp_port() {
  hil::UdpSocket probe(hil::Endpoint{0x7F000001u, 0});
  return probe.local_endpoint().port;
}

// Every core busy for the lifetime of the object: one spinning thread per core at the test's
// own priority, plus a nice'd shell loop (another process, as the issue measured it).
class BusyCores {
 public:
  BusyCores() {
    const unsigned n = std::max(1u, std::thread::hardware_concurrency());
    for (unsigned i = 0; i < n; ++i)
      threads_.emplace_back([this] {
        volatile std::uint64_t x = 0;
        while (!stop_.load(std::memory_order_relaxed)) x = x + 1;
      });
    hog_ = std::make_unique<Process>(std::vector<std::string>{"/usr/bin/nice", "-n", "10", "/bin/sh", "-c",
                                                              "while :; do :; done"});
  }
  ~BusyCores() {
    stop_.store(true);
    for (auto& t : threads_) t.join();
  }
  unsigned threads() const { return static_cast<unsigned>(threads_.size()); }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
  std::unique_ptr<Process> hog_;  // SIGKILLed by its destructor
};

// A private key file for hil.key_file and --key-file (chmod 600, as both sides demand).
std::string write_key_file(const fs::path& dir, const std::string& hex) {
  fs::create_directories(dir);
  const fs::path p = dir / "session.key";
  std::ofstream(p) << "# trackbench HIL session key (test)\n" << hex << "\n";
  fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  return p.string();
}
const std::string kKeyHex = "4f1c2a9e77d05b3866e1f0c2d9a4b7e35a0c6d1e8f2b4c7a9d0e3f5a6b8c1d2e";

// The number after `label` in the emulator's summary line ("wrong peer 12"); -1 if absent.
long long summary_number(const std::string& output, const std::string& label) {
  const std::size_t line = output.rfind("board-emu plant_on_board:") != std::string::npos
                               ? output.rfind("board-emu plant_on_board:")
                               : output.rfind("board-emu controller_on_board:");
  if (line == std::string::npos) return -1;
  const std::size_t at = output.find(label, line);
  if (at == std::string::npos) return -1;
  return std::stoll(output.substr(at + label.size()));
}

// Another local process that speaks the protocol but holds no key: it can say HELLO, ARM with a
// guessed tag, and send WHEEL_COMMANDs, and it counts what the board sends back.
class Intruder {
 public:
  Intruder() : socket_(hil::Endpoint{0x7F000001u, 0}) {}
  int port() const { return socket_.local_endpoint().port; }
  void send(const hil::Endpoint& to, const hil::Payload& p, const hil::SessionKey* key = nullptr) {
    const hil::Datagram d = hil::encode(++sequence_, 0.0, p, key);
    socket_.send_to(to, d.data(), d.size);
  }
  // The first datagram of `type` within `timeout`; the others that come are counted.
  std::optional<hil::Message> receive(hil::MessageType type, milliseconds timeout) {
    std::array<std::uint8_t, 256> buf{};
    for (const auto end = std::chrono::steady_clock::now() + timeout;;) {
      const auto r = socket_.receive_until(buf.data(), buf.size(), end);
      if (r.status != hil::UdpSocket::Status::kDatagram) return std::nullopt;
      const hil::Decoded d = hil::decode(buf.data(), r.size);
      if (!d.ok()) continue;
      ++received_[static_cast<std::size_t>(d.message.header.type)];
      if (d.message.header.type == type) return d.message;
    }
  }
  // Counts what arrives for `duration`.
  void drain(milliseconds duration) { receive(static_cast<hil::MessageType>(0), duration); }
  std::uint64_t received(hil::MessageType type) const { return received_[static_cast<std::size_t>(type)]; }
  // HELLO, then an ARM tagged with a key it guessed (with `key`: the real one). The board's
  // answer to the ARM (ACK or BUSY), or to the HELLO if that was BUSY.
  std::optional<hil::Message> try_to_arm(const hil::Endpoint& board, const hil::SharedKey* key = nullptr) {
    hil::HelloMessage hello{0x1DEA, hil::random_nonce()};
    send(board, hello);
    std::optional<hil::Message> answer;
    for (const auto end = std::chrono::steady_clock::now() + milliseconds(1000);
         !answer && std::chrono::steady_clock::now() < end;) {
      auto m = receive(hil::MessageType::kChallenge, milliseconds(100));
      if (!m && received(hil::MessageType::kBusy) > busy_seen_) {
        busy_seen_ = received(hil::MessageType::kBusy);
        hil::Message busy;
        busy.header.type = hil::MessageType::kBusy;
        busy.payload = hil::BusyMessage{};
        return busy;
      }
      answer = m;
    }
    if (!answer) return std::nullopt;
    hil::SessionKey guess;
    guess.bytes.fill(0x42);
    if (key) guess = hil::derive_session_key(*key, hello.nonce, std::get<hil::ChallengeMessage>(answer->payload).nonce);
    send(board, hil::ArmMessage{0x1DEA, 0.05}, &guess);
    if (auto ack = receive(hil::MessageType::kAck, milliseconds(500))) return ack;
    if (received(hil::MessageType::kBusy) > busy_seen_) {
      busy_seen_ = received(hil::MessageType::kBusy);
      hil::Message busy;
      busy.header.type = hil::MessageType::kBusy;
      return busy;
    }
    return std::nullopt;
  }

 private:
  hil::UdpSocket socket_;
  std::uint32_t sequence_ = 0;
  std::array<std::uint64_t, 16> received_{};
  std::uint64_t busy_seen_ = 0;
};

// WHEEL_COMMANDs at `rad_s` on both wheels, one per millisecond: what an intruder drives with.
void send_commands(Intruder& intruder, const hil::Endpoint& board, int n, double rad_s) {
  for (int i = 0; i < n; ++i) {
    intruder.send(board, hil::WheelCommandMessage{0, hil::CommandKind::kWheelSpeeds, rad_s, rad_s});
    std::this_thread::sleep_for(milliseconds(1));
  }
}

// Issue 19, item 1, before a run. A board without a key serves whoever arms it first: another
// local process that got there first holds the session, and the run says so in one line, naming
// that process's port (it used to wait 1 s and say "did not acknowledge ARM", nothing else).
TEST(HilCli, ARunAgainstABoardAnIntruderArmedFirstSaysTheBoardIsBusyAndByWhom) {
  Board board("plant_on_board", {"--session-timeout", "30"});
  ASSERT_GT(board.port(), 0);
  Intruder intruder;
  // An open board (no --key-file) arms for anyone: the intruder's HELLO and ARM get an ACK.
  const auto answer = intruder.try_to_arm(board.endpoint());
  ASSERT_TRUE(answer && answer->header.type == hil::MessageType::kAck) << board.process().output();
  ASSERT_EQ(std::get<hil::AckMessage>(answer->payload).result, hil::AckResult::kAccepted);
  const fs::path out = fresh_dir("busy_before");
  std::string output;
  const int code = run(kPlantOnBoard, out, board.port(), 0.5, {kTolerant}, &output);
  EXPECT_EQ(code, 3) << output;
  EXPECT_NE(output.find("hil: board 127.0.0.1:" + std::to_string(board.port()) +
                        " is busy with another session (from 127.0.0.1:" + std::to_string(intruder.port()) + ")"),
            std::string::npos)
      << output;
  EXPECT_FALSE(fs::exists(out / "trajectory.csv"));
}

// Issue 19, item 1, before a run. With a key on both sides, an intruder that tries first gets
// a CHALLENGE, and its ARM (tagged with a guess) is refused as not authenticated; its commands
// then get no ENCODER, and the run that follows arms and completes.
TEST(HilCli, WithAKeyAnIntruderCannotArmTheBoardBeforeTheRunWhichThenCompletes) {
  const fs::path out = fresh_dir("key_before");
  const std::string key = write_key_file(out.parent_path() / "key_before_key", kKeyHex);
  Board board("plant_on_board", {"--key-file", key});
  ASSERT_GT(board.port(), 0) << board.process().output();
  Intruder intruder;
  const auto answer = intruder.try_to_arm(board.endpoint());
  ASSERT_TRUE(answer && answer->header.type == hil::MessageType::kAck) << board.process().output();
  EXPECT_EQ(std::get<hil::AckMessage>(answer->payload).result, hil::AckResult::kRefusedNotAuthenticated);
  send_commands(intruder, board.endpoint(), 50, 10.0);
  intruder.drain(milliseconds(100));
  EXPECT_EQ(intruder.received(hil::MessageType::kEncoder), 0u);
  std::string output;
  const int code = run(kPlantOnBoard, out, board.port(), 0.5, {kTolerant, "hil.key_file=" + key}, &output);
  ASSERT_EQ(code, 0) << output << board.process().output();
  const std::string summary = board.finish();
  EXPECT_EQ(summary_number(summary, "arms refused (not authenticated) "), 1) << summary;
  EXPECT_EQ(summary_number(summary, "sessions "), 1) << summary;
  EXPECT_EQ(summary.find("session with 127.0.0.1:" + std::to_string(intruder.port()) + " started"),
            std::string::npos)
      << summary;
}

// Issue 19, item 1, during a run. While an authenticated run is live, an intruder's HELLO is
// answered BUSY and its 200 WHEEL_COMMANDs at 10 rad/s are dropped unread and counted (wrong
// peer); it gets no ENCODER, and the run completes with no fault.
TEST(HilCli, DuringAnAuthenticatedRunAnIntrudersCommandsAreIgnoredAndCounted) {
  const fs::path out = fresh_dir("key_during");
  const std::string key = write_key_file(out.parent_path() / "key_during_key", kKeyHex);
  Board board("plant_on_board", {"--key-file", key});
  ASSERT_GT(board.port(), 0) << board.process().output();
  auto p = start_run(kPlantOnBoard, out, board.port(), 1.5, {kTolerant, "hil.key_file=" + key});
  ASSERT_NE(board.process().wait_for_line("running", milliseconds(10000)), "") << board.process().output();
  Intruder intruder;
  const auto answer = intruder.try_to_arm(board.endpoint());
  ASSERT_TRUE(answer) << board.process().output();
  EXPECT_EQ(answer->header.type, hil::MessageType::kBusy);
  send_commands(intruder, board.endpoint(), 200, 10.0);
  intruder.drain(milliseconds(50));
  ASSERT_EQ(p->wait(milliseconds(30000)), 0) << p->output();
  EXPECT_EQ(intruder.received(hil::MessageType::kEncoder), 0u);
  const std::string summary = board.finish();
  EXPECT_EQ(summary_number(summary, "wrong peer "), 200) << summary;
  EXPECT_EQ(summary_number(summary, "busy answers "), 1) << summary;
  EXPECT_EQ(summary_number(summary, "sessions "), 1) << summary;
  const std::string json = read_text(out / "metrics.json");
  EXPECT_EQ(json_number(json, "hil_faults"), 0.0);
  EXPECT_EQ(json_number(json, "hil_packets_unauthenticated"), 0.0);
}

// Issue 19, item 1, after a run. Once the run's DISARM has ended its session the board is
// free, but an intruder without the key still cannot start one: its ARM is refused, and its
// commands get no ENCODER (the emulator used to log the intruder's session right after DISARM).
TEST(HilCli, AfterTheRunsDisarmAnIntruderWithoutTheKeyCannotStartASession) {
  const fs::path out = fresh_dir("key_after");
  const std::string key = write_key_file(out.parent_path() / "key_after_key", kKeyHex);
  Board board("plant_on_board", {"--key-file", key});
  ASSERT_GT(board.port(), 0) << board.process().output();
  std::string output;
  ASSERT_EQ(run(kPlantOnBoard, out, board.port(), 0.3, {kTolerant, "hil.key_file=" + key}, &output), 0) << output;
  ASSERT_NE(board.process().wait_for_line("ended: DISARM", milliseconds(5000)), "") << board.process().output();
  Intruder intruder;
  const auto answer = intruder.try_to_arm(board.endpoint());
  ASSERT_TRUE(answer && answer->header.type == hil::MessageType::kAck) << board.process().output();
  EXPECT_EQ(std::get<hil::AckMessage>(answer->payload).result, hil::AckResult::kRefusedNotAuthenticated);
  send_commands(intruder, board.endpoint(), 100, 10.0);
  intruder.drain(milliseconds(100));
  EXPECT_EQ(intruder.received(hil::MessageType::kEncoder), 0u);
  const std::string summary = board.finish();
  EXPECT_EQ(summary_number(summary, "sessions "), 1) << summary;
  EXPECT_EQ(summary.find("session with 127.0.0.1:" + std::to_string(intruder.port()) + " started"),
            std::string::npos)
      << summary;
}

// Issue 19, item 1. A testbed whose key file holds another key than the board's is refused at
// the ARM, in one line naming the key file; one without a key file is told the board wants one.
TEST(HilCli, ARunWithTheWrongKeyOrNoKeyIsRefusedInOneLineNamingWhy) {
  const fs::path out = fresh_dir("key_wrong");
  const std::string key = write_key_file(out.parent_path() / "key_wrong_board", kKeyHex);
  const fs::path other_dir = out.parent_path() / "key_wrong_testbed";
  fs::create_directories(other_dir);
  const std::string other = write_key_file(other_dir, std::string(64, 'e'));
  Board board("plant_on_board", {"--key-file", key});
  ASSERT_GT(board.port(), 0) << board.process().output();
  std::string output;
  EXPECT_EQ(run(kPlantOnBoard, out, board.port(), 0.3, {kTolerant, "hil.key_file=" + other}, &output), 3);
  EXPECT_NE(output.find("refused the ARM as not authenticated: hil.key_file (" + other +
                        ") does not hold the board's key"),
            std::string::npos)
      << output;
  EXPECT_EQ(run(kPlantOnBoard, out, board.port(), 0.3, {kTolerant}, &output), 3);
  EXPECT_NE(output.find("accepts only authenticated sessions: set hil.key_file"), std::string::npos) << output;
}

// Issue 19, item 2. A flood made the board lose 12 % of the commands while the testbed's
// metrics said 0 % (it counted only what it missed). The emulator now drops 12 % of the session's
// commands on arrival (seeded), and the board's counts in its replies and in the DISARM's ACK
// give the testbed the exact number: hil_commands_lost_on_board equals what the emulator says it
// dropped, and the testbed's own loss stays 0.
TEST(HilCli, CommandsLostOnTheBoardsSideAreCountedExactlyInTheMetrics) {
  Board board("plant_on_board", {"--drop-commands", "12", "--seed", "4"});
  ASSERT_GT(board.port(), 0);
  const fs::path out = fresh_dir("board_loss");
  std::string output;
  ASSERT_EQ(run(kPlantOnBoard, out, board.port(), 2.0, {kTolerant}, &output), 0) << output;
  ASSERT_NE(board.process().wait_for_line("ended: DISARM", milliseconds(5000)), "") << board.process().output();
  const std::string summary = board.finish();
  const long long dropped = summary_number(summary, "commands dropped on receipt ");
  const std::string json = read_text(out / "metrics.json");
  const double lost = json_number(json, "hil_commands_lost_on_board");
  const double received = json_number(json, "hil_board_received");
  // 2 s at 100 Hz: 200 ticks, plus the zero commands before the first reading; 12 % of ~201
  // is ~24 (sd 4.6), so a seed that drops none is out of the question.
  EXPECT_GT(dropped, 5) << summary;
  EXPECT_EQ(lost, static_cast<double>(dropped)) << summary << json;
  EXPECT_NEAR(json_number(json, "hil_board_loss_pct"), 100.0 * lost / (lost + received), 1e-6);
  EXPECT_GE(lost + received, 200.0);
  EXPECT_EQ(json_number(json, "hil_packets_lost"), 0.0);
  EXPECT_EQ(json_number(json, "hil_loss_pct"), 0.0);
}

// Issue 19, item 2. Without drops the board received every command: 0 lost on its side.
TEST(HilCli, WithoutDropsTheBoardReportsEveryCommandReceived) {
  Board board("plant_on_board");
  ASSERT_GT(board.port(), 0);
  const fs::path out = fresh_dir("board_no_loss");
  std::string output;
  ASSERT_EQ(run(kPlantOnBoard, out, board.port(), 1.0, {kTolerant}, &output), 0) << output;
  const std::string json = read_text(out / "metrics.json");
  EXPECT_EQ(json_number(json, "hil_commands_lost_on_board"), 0.0) << json;
  EXPECT_EQ(json_number(json, "hil_board_loss_pct"), 0.0);
  EXPECT_GE(json_number(json, "hil_board_received"), 100.0);
}

// Version 2 changed every size. A testbed of version 1 that says anything to the emulator gets
// one answer in version 2, so it can report the mismatch in one line instead of timing out.
TEST(HilCli, TheEmulatorAnswersAVersionOneTestbedSoItCanSayWhichVersionItMet) {
  Board board("plant_on_board");
  ASSERT_GT(board.port(), 0);
  hil::UdpSocket old(hil::Endpoint{0x7F000001u, 0});
  hil::Datagram d = hil::encode(1, 0.0, hil::ArmMessage{1, 0.05});
  d.bytes[5] = 1;  // version 1; the CRC is not checked before the version
  ASSERT_TRUE(old.send_to(board.endpoint(), d.data(), d.size));
  std::array<std::uint8_t, 256> buf{};
  const auto r = old.receive_until(buf.data(), buf.size(), std::chrono::steady_clock::now() + milliseconds(2000));
  ASSERT_EQ(r.status, hil::UdpSocket::Status::kDatagram);
  EXPECT_EQ(buf[4], 0);
  EXPECT_EQ(buf[5], 2);  // the version field, at the same offset in every version
  EXPECT_NE(board.process().wait_for_line("speaks trackbench HIL protocol version 1, this board speaks version 2",
                                          milliseconds(2000)),
            "")
      << board.process().output();
}

// Issue 13, item 1. Building the Simulation took ~250 ms on the loaded machine; it used
// to sit between the board's ACK and the first tick and so ate the 50 ms watchdog (exit 3 at
// t = 0). The README's two HIL runs, each against a fresh emulator, with every core kept busy:
// all must complete. The watchdog is 0.25 s, not the README's 0.05 s: with every core busy this
// VM freezes for ~100 ms (see the top of this file), which trips a 50 ms watchdog anywhere in
// the run; 0.25 s is 2.5 times the freeze and still shorter than the build the issue measured.
// Five runs keep CI short; the closing note of issue 13 reports 20 by hand. The bridge-level
// test HilLoopback.TheWatchdogStartsWithTheFirstExchangeNotAtTheAck pins the behaviour exactly.
TEST(HilCli, TheReadmeHilRunsCompleteWithEveryCoreBusy) {
  BusyCores busy;
  const char* const modes[] = {"controller_on_board", "plant_on_board", "controller_on_board",
                               "plant_on_board", "controller_on_board"};
  int k = 0;
  for (const char* mode : modes) {
    Board board(mode);
    ASSERT_GT(board.port(), 0);
    const bool controller = std::string(mode) == "controller_on_board";
    const fs::path out = fresh_dir("busy_" + std::to_string(k++));
    std::string output;
    const int code = run(controller ? kControllerOnBoard : kPlantOnBoard, out, board.port(), 1.0,
                         {"hil.timeout_s=0.25"}, &output);
    EXPECT_EQ(code, 0) << mode << " run " << k << " with " << busy.threads() << " busy threads:\n" << output;
    const std::string json = read_text(out / "metrics.json");
    EXPECT_EQ(json_number(json, "hil_faults"), 0.0) << mode;
  }
}

// Issue 22: the controllers added for the comparison run on the host against a real board as
// the built-ins do (the predictive ones get their horizon from the host's reference).
TEST(HilCli, TheModernControllersRunOnTheHostAgainstTheBoard) {
  for (const char* name : {"mpc_ltv", "nmpc", "mppi", "regulated_pure_pursuit", "graceful"}) {
    Board board("plant_on_board");
    ASSERT_GT(board.port(), 0);
    const fs::path out = fresh_dir(std::string("modern_") + name);
    std::string output;
    const int code = run(kPlantOnBoard, out, board.port(), 1.0,
                         {kTolerant, std::string("controller={name: ") + name + "}"}, &output);
    EXPECT_EQ(code, 0) << name << ":\n" << output;
    const std::string json = read_text(out / "metrics.json");
    EXPECT_NE(json.find("\"status\": \"completed\""), std::string::npos) << name << ": " << json;
    EXPECT_NE(json.find("\"controller\": \"" + std::string(name) + "\""), std::string::npos) << json;
    EXPECT_EQ(json_number(json, "control_ticks"), 100.0) << name;
    // Every step was timed, and a step of these controllers takes well under the period here.
    EXPECT_GT(json_number(json, "step_time_max_s"), 0.0) << name;
  }
}

// A version-3 datagram with a valid CRC: a sender of another protocol version.
hil::Datagram other_version(std::uint32_t sequence) {
  hil::Datagram d = hil::encode(sequence, 0.0, hil::HeartbeatMessage{});
  d.bytes[5] = 3;
  const std::uint32_t crc = hil::crc32_of(d.data(), d.size - 4);
  for (std::size_t i = 0; i < 4; ++i) d.bytes[d.size - 4 + i] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
  return d;
}

// Issue 13, item 2. Another local process aims at the testbed's port from its own port, from
// before the run starts to after it ends: datagrams of protocol version 3 (they used to abort
// the arm: the version was checked before the sender), a flood of valid-CRC WHEEL_COMMANDs at
// 50,000/s (they used to crowd the board's answers out of the queue until the watchdog
// tripped), and commands numbered 2^31 past the board's. The testbed's socket is connected to
// the board, so the kernel drops all of it: the run arms, completes, and never sees any of it.
TEST(HilCli, AnotherLocalProcessCannotAbortTheArmStarveTheLinkOrMoveItsSequence) {
  Board board("controller_on_board");
  ASSERT_GT(board.port(), 0);
  const int testbed_port = free_udp_port();
  const hil::Endpoint testbed{0x7F000001u, static_cast<std::uint16_t>(testbed_port)};
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> sent{0};
  std::thread hostile([&] {
    hil::UdpSocket socket(hil::Endpoint{0x7F000001u, 0});
    std::uint32_t seq = 1;
    // 50 datagrams per millisecond: 50,000/s, one in ten of another version, so the testbed's
    // queue is never without them, during the arm handshake included.
    for (auto next = std::chrono::steady_clock::now(); !stop.load(); next += milliseconds(1)) {
      for (int i = 0; i < 50; ++i) {
        const hil::Datagram d =
            i % 10 == 0 ? other_version(seq)
                        : hil::encode(seq + 0x80000000u, 0.0,
                                      hil::WheelCommandMessage{seq, hil::CommandKind::kWheelSpeeds, 9.0, -9.0});
        ++seq;
        if (socket.send_to(testbed, d.data(), d.size)) ++sent;
      }
      std::this_thread::sleep_until(next + milliseconds(1));  // pacing of the flood only
    }
  });
  const fs::path out = fresh_dir("hostile");
  std::string output;
  const int code = run(kControllerOnBoard, out, board.port(), 1.0,
                       {"hil.bind_port=" + std::to_string(testbed_port), kTolerant}, &output);
  stop.store(true);
  hostile.join();
  ASSERT_EQ(code, 0) << output;
  EXPECT_GT(sent.load(), 20000u);  // the flood really ran (a second of it at 50k/s)
  const std::string json = read_text(out / "metrics.json");
  EXPECT_EQ(json_number(json, "hil_faults"), 0.0);
  EXPECT_EQ(json_number(json, "hil_version_mismatch"), 0.0);
  EXPECT_EQ(json_number(json, "hil_packets_wrong_peer"), 0.0);  // dropped by the kernel, unread
  EXPECT_EQ(json_number(json, "hil_packets_reordered"), 0.0);
  EXPECT_EQ(json_number(json, "hil_seq_anomalies"), 0.0);
  EXPECT_EQ(json_number(json, "hil_ticks"), 100.0);
}

// One UDP datagram with a forged source (address and port), sent through a raw socket: what a
// local process with CAP_NET_RAW can do that no connect() filters. false: no raw socket here.
bool send_forged(const hil::Endpoint& from, const hil::Endpoint& to, const hil::Datagram& payload) {
  const int fd = ::socket(AF_INET, SOCK_RAW, IPPROTO_RAW);
  if (fd < 0) return false;
  std::vector<std::uint8_t> packet(sizeof(iphdr) + sizeof(udphdr) + payload.size);
  auto* ip = reinterpret_cast<iphdr*>(packet.data());
  ip->version = 4;
  ip->ihl = 5;
  ip->ttl = 64;
  ip->protocol = IPPROTO_UDP;
  ip->saddr = htonl(from.address);
  ip->daddr = htonl(to.address);  // total length and header checksum: the kernel fills them in
  auto* udp = reinterpret_cast<udphdr*>(packet.data() + sizeof(iphdr));
  udp->source = htons(from.port);
  udp->dest = htons(to.port);
  udp->len = htons(static_cast<std::uint16_t>(sizeof(udphdr) + payload.size));
  udp->check = 0;  // IPv4: no UDP checksum
  std::copy(payload.data(), payload.data() + payload.size, packet.data() + sizeof(iphdr) + sizeof(udphdr));
  sockaddr_in dst{};
  dst.sin_family = AF_INET;
  dst.sin_addr.s_addr = htonl(to.address);
  const ssize_t n = ::sendto(fd, packet.data(), packet.size(), 0, reinterpret_cast<sockaddr*>(&dst), sizeof dst);
  ::close(fd);
  return n == static_cast<ssize_t>(packet.size());
}

// Issue 13, item 2. A datagram that claims to be the board's (its address and port, forged
// through a raw socket) with a sequence number pushed almost 2^31 ahead used to become the new
// baseline, so every later datagram of the real board was "late" and the watchdog tripped. A
// jump beyond the window (hil::kSequenceJumpLimit) is now counted and dropped.
TEST(HilCli, AForgedDatagramWithASequenceJumpIsCountedAndDoesNotPoisonTheSequence) {
  Board board("controller_on_board");
  ASSERT_GT(board.port(), 0);
  const int testbed_port = free_udp_port();
  const hil::Endpoint testbed{0x7F000001u, static_cast<std::uint16_t>(testbed_port)};
  const fs::path out = fresh_dir("forged");
  auto p = start_run(kControllerOnBoard, out, board.port(), 1.0,
                     {"hil.bind_port=" + std::to_string(testbed_port), kTolerant});
  // "running": the first STATE came, so the testbed has the ACK and its sequence baseline.
  ASSERT_NE(board.process().wait_for_line("running", milliseconds(10000)), "") << board.process().output();
  // The board has sent a few hundred datagrams at most: 0x7FFF0000 is ~2^31 ahead of them.
  const bool forged = send_forged(board.endpoint(), testbed, hil::encode(0x7FFF0000u, 0.0, hil::HeartbeatMessage{}));
  const int why = errno;
  const int code = p->wait(milliseconds(30000));
  if (!forged) GTEST_SKIP() << "no raw socket (needs CAP_NET_RAW): " << std::strerror(why);
  ASSERT_EQ(code, 0) << p->output();
  const std::string json = read_text(out / "metrics.json");
  EXPECT_EQ(json_number(json, "hil_seq_anomalies"), 1.0);
  EXPECT_EQ(json_number(json, "hil_packets_reordered"), 0.0);
  EXPECT_EQ(json_number(json, "hil_faults"), 0.0);
}

// Issue 19, item 1. With a key, a datagram that claims to be the board's (its address and port,
// forged through a raw socket) but carries no valid session tag is counted unauthenticated and
// dropped: the run completes, its sequence untouched. Without the key the testbed could not
// tell it from the board's.
TEST(HilCli, AForgedDatagramWithoutTheSessionTagIsCountedUnauthenticated) {
  const fs::path out = fresh_dir("forged_tag");
  const std::string key = write_key_file(out.parent_path() / "forged_tag_key", kKeyHex);
  Board board("plant_on_board", {"--key-file", key});
  ASSERT_GT(board.port(), 0) << board.process().output();
  const int testbed_port = free_udp_port();
  const hil::Endpoint testbed{0x7F000001u, static_cast<std::uint16_t>(testbed_port)};
  auto p = start_run(kPlantOnBoard, out, board.port(), 1.0,
                     {"hil.bind_port=" + std::to_string(testbed_port), kTolerant, "hil.key_file=" + key});
  ASSERT_NE(board.process().wait_for_line("running", milliseconds(10000)), "") << board.process().output();
  // 10 rad/s as if read from the encoders, numbered a little ahead of the board's datagrams.
  hil::EncoderMessage fake;
  fake.speeds = {10.0, 10.0};
  fake.odometry = {5.0, 5.0, 0.0};
  const bool forged = send_forged(board.endpoint(), testbed, hil::encode(100, 0.0, fake));
  const int why = errno;
  const int code = p->wait(milliseconds(30000));
  if (!forged) GTEST_SKIP() << "no raw socket (needs CAP_NET_RAW): " << std::strerror(why);
  ASSERT_EQ(code, 0) << p->output();
  const std::string json = read_text(out / "metrics.json");
  EXPECT_EQ(json_number(json, "hil_packets_unauthenticated"), 1.0);
  EXPECT_EQ(json_number(json, "hil_packets_reordered"), 0.0);
  EXPECT_EQ(json_number(json, "hil_packets_duplicated"), 0.0);
  EXPECT_EQ(json_number(json, "hil_faults"), 0.0);
}

// Issue 13, item 2. The emulator flips 1-3 bits in 20 % of its datagrams and loses none. Each
// corrupted one arrived (it fails the CRC) and is counted malformed; none is lost, so the loss
// share is 0 % (it used to be about 20 %: the gap a corrupted datagram leaves was counted lost).
TEST(HilCli, CorruptedDatagramsAreCountedMalformedNotLost) {
  Board board("controller_on_board", {"--corrupt", "20", "--seed", "3"});
  ASSERT_GT(board.port(), 0);
  const fs::path out = fresh_dir("corrupt");
  std::string output;
  const int code = run(kControllerOnBoard, out, board.port(), 2.0,
                       {"hil.pacing=none", "hil.timeout_s=0.5", "hil.reply_timeout_s=0.05"}, &output);
  ASSERT_EQ(code, 0) << output;
  const std::string json = read_text(out / "metrics.json");
  // About 200 answers and 2 heartbeats, 20 % corrupted: 40 expected, sd 5.7.
  EXPECT_GT(json_number(json, "hil_packets_malformed"), 15.0);
  EXPECT_EQ(json_number(json, "hil_packets_lost"), 0.0);
  EXPECT_EQ(json_number(json, "hil_loss_pct"), 0.0);
}

// Issue 13, item 3. The emulator used to lock onto the first testbed for its lifetime: a second
// run from a new port was "wrong peer" and could not arm. A session ends at DISARM.
TEST(HilCli, ASecondRunAgainstTheSameEmulatorArmsAndCompletes) {
  Board board("controller_on_board");
  ASSERT_GT(board.port(), 0);
  for (int k = 0; k < 2; ++k) {
    const fs::path out = fresh_dir("second_run_" + std::to_string(k));
    std::string output;
    EXPECT_EQ(run(kControllerOnBoard, out, board.port(), 0.3, {"hil.pacing=none", kTolerant}, &output), 0)
        << "run " << k + 1 << ":\n" << output;
    EXPECT_TRUE(fs::exists(out / "trajectory.csv")) << k;
  }
  EXPECT_NE(board.process().wait_for_line("ended: DISARM", milliseconds(5000)), "");
  EXPECT_NE(board.process().wait_for_line("ended: DISARM", milliseconds(5000)), "") << board.process().output();
}

// Issue 13, item 3. While a run is live another process sends the emulator a valid ARM from its
// own port: it gets no ACK (since issue 19: a BUSY) and the run goes on to complete.
TEST(HilCli, AnArmFromAnotherProcessDuringALiveSessionDoesNotTakeTheBoardOver) {
  Board board("controller_on_board");
  ASSERT_GT(board.port(), 0);
  const fs::path out = fresh_dir("intruder");
  auto p = start_run(kControllerOnBoard, out, board.port(), 1.0, {kTolerant});
  ASSERT_NE(board.process().wait_for_line("running", milliseconds(10000)), "") << board.process().output();
  hil::UdpSocket intruder(hil::Endpoint{0x7F000001u, 0});
  const hil::Datagram arm = hil::encode(1, 0.0, hil::ArmMessage{77, 0.05});
  ASSERT_TRUE(intruder.send_to(board.endpoint(), arm.data(), arm.size));
  bool acked = false;
  std::array<std::uint8_t, 256> buf{};
  // The board's answer to an ARM takes microseconds on loopback; 300 ms is a generous bound for
  // an answer that must not come at all.
  for (const auto end = std::chrono::steady_clock::now() + milliseconds(300);;) {
    const auto r = intruder.receive_until(buf.data(), buf.size(), end);
    if (r.status != hil::UdpSocket::Status::kDatagram) break;
    const hil::Decoded d = hil::decode(buf.data(), r.size);
    if (d.ok() && std::holds_alternative<hil::AckMessage>(d.message.payload)) acked = true;
  }
  EXPECT_FALSE(acked);
  ASSERT_EQ(p->wait(milliseconds(30000)), 0) << p->output();
  EXPECT_NE(board.process().wait_for_line("ignored", milliseconds(5000)), "") << board.process().output();
  EXPECT_EQ(json_number(read_text(out / "metrics.json"), "hil_faults"), 0.0);
}

// Issue 13, item 3. A testbed that armed the emulator and then went silent (killed, so no
// DISARM) holds the session for --session-timeout only; the next run then arms.
TEST(HilCli, ASessionWhoseTestbedFellSilentEndsAndTheNextRunArms) {
  Board board("controller_on_board", {"--session-timeout", "0.3"});
  ASSERT_GT(board.port(), 0);
  Intruder first;  // a testbed of its own, on an open board: it arms
  const auto answer = first.try_to_arm(board.endpoint());
  ASSERT_TRUE(answer && answer->header.type == hil::MessageType::kAck) << board.process().output();
  ASSERT_NE(board.process().wait_for_line("armed", milliseconds(5000)), "");
  // `first` says nothing more. The next run resends its ARM every 100 ms for up to 2 s.
  const fs::path out = fresh_dir("after_silence");
  std::string output;
  EXPECT_EQ(run(kControllerOnBoard, out, board.port(), 0.3, {"hil.pacing=none", "hil.arm_timeout_s=2", kTolerant},
                &output),
            0)
      << output;
  EXPECT_NE(board.process().wait_for_line("ended: no valid datagram for 0.3 s", milliseconds(5000)), "")
      << board.process().output();
}

// Issue 13, item 4. SIGTERM (kill) and SIGHUP (the terminal closed) stop a HIL run as Ctrl-C
// does: the board is sent DISARM, the temporaries (.trajectory.csv.tmp) are removed, nothing is
// left under a real name, and the exit code is 128 + the signal's number. They used to kill the
// process outright: no DISARM, and the temporary left behind.
TEST(HilCli, SigtermSighupAndSigintStopAHilRunWithDisarmAndNoTemporariesLeft) {
  const std::pair<int, int> cases[] = {{SIGTERM, 143}, {SIGHUP, 129}, {SIGINT, 130}};
  for (const auto& [signal_number, expected_code] : cases) {
    SCOPED_TRACE(strsignal(signal_number));
    Board board("controller_on_board");
    ASSERT_GT(board.port(), 0);
    const fs::path out = fresh_dir("signal_" + std::to_string(signal_number));
    auto p = start_run(kControllerOnBoard, out, board.port(), 30.0, {kTolerant});
    // "running": the board got the run's first STATE, so the signal lands in the tick loop.
    ASSERT_NE(board.process().wait_for_line("running", milliseconds(10000)), "") << board.process().output();
    p->signal(signal_number);
    const int code = p->wait(milliseconds(10000));
    EXPECT_FALSE(p->ended_by_signal()) << "killed by the signal instead of stopping";
    EXPECT_EQ(code, expected_code) << p->output();
    EXPECT_NE(p->output().find("interrupted"), std::string::npos) << p->output();
    for (const auto& entry : fs::directory_iterator(out))
      ADD_FAILURE() << "left behind: " << entry.path().filename();
    EXPECT_NE(board.process().wait_for_line("ended: DISARM", milliseconds(5000)), "") << board.process().output();
  }
}

// Issue 13, item 14. The emulator's fault flags took whatever CLI11's own checks let through: a
// delay of 1e9 ms, a jitter of 1e300 ms, `--stop-after nan` (NaN fails every comparison, so it
// passes CLI::Range). Each is one line and exit code 2 now, before a socket is bound; and CLI11's
// own errors are one line too (they were two: "Run with --help for more information.").
TEST(HilCli, TheEmulatorRefusesAbsurdOrNotANumberFlagsInOneLine) {
  const std::string help = " (see trackbench-board-emu --help)\n";
  const std::pair<std::vector<std::string>, std::string> cases[] = {
      {{"--delay-ms", "1e9"}, "--delay-ms: expected a finite number in [0, 10000], got '1e9'"},
      {{"--jitter-ms", "1e300"}, "--jitter-ms: expected a finite number in [0, 10000], got '1e300'"},
      {{"--stop-after", "nan"}, "--stop-after: expected a finite number in [-1, 86400] (-1: never), got 'nan'"},
      {{"--stall-after", "inf"}, "--stall-after: expected a finite number in [-1, 86400] (-1: never), got 'inf'"},
      {{"--loss", "nan"}, "--loss: expected a finite number in [0, 100], got 'nan'"},
      {{"--duration", "1e308"}, "--duration: expected a finite number in [0.001, 2592000], got '1e308'"},
      {{"--bogus"}, "The following argument was not expected: --bogus"},
  };
  for (const auto& [args, message] : cases) {
    std::vector<std::string> argv{trackbench::testing::built(BOARD_EMU_EXE), "--port", "0"};
    argv.insert(argv.end(), args.begin(), args.end());
    Process p(argv);
    EXPECT_EQ(p.wait(milliseconds(10000)), 2) << args[0];
    EXPECT_EQ(p.output(), "trackbench-board-emu: " + message + help) << args[0];
  }
  Process h({trackbench::testing::built(BOARD_EMU_EXE), "--help"});
  EXPECT_EQ(h.wait(milliseconds(10000)), 0);
  EXPECT_NE(h.output().find("--delay-ms"), std::string::npos) << h.output();
}

// Issue 13, item 14. `trackbench run --quiet` still printed "hil pacer: deadline missed ..." for
// every missed deadline (the first 20, then every 100th). Quiet is quiet now; the misses are
// still counted in metrics.json, and without --quiet the lines are still printed. A frame every
// tick at 640 x 480 with 4x anti-aliasing costs llvmpipe far more than the 10 ms period, so the
// ticks miss their deadlines for sure; the watchdog and the emulator's session are set long
// enough (5 s, 10 s) that the slow ticks do not trip them.
TEST(HilCli, QuietSilencesTheMissedDeadlineLinesWhichAreStillCounted) {
  const std::vector<std::string> slow_frames = {"render.enabled=true", "render.every_s=0.01", "render.width=640",
                                                "render.height=480",   "render.msaa_samples=4", "hil.timeout_s=5"};
  for (const bool quiet : {true, false}) {
    SCOPED_TRACE(quiet ? "--quiet" : "not quiet");
    Board board("controller_on_board", {"--session-timeout", "10"});
    ASSERT_GT(board.port(), 0);
    const fs::path out = fresh_dir(quiet ? "deadlines_quiet" : "deadlines_loud");
    std::vector<std::string> argv{trackbench::testing::built(TRACKBENCH_EXE), "run", kControllerOnBoard, "--out", out.string(),
                                  "--set", "hil.board_port=" + std::to_string(board.port()),
                                  "--set", "duration_s=0.3"};
    if (quiet) argv.push_back("--quiet");
    for (const auto& set : slow_frames) {
      argv.push_back("--set");
      argv.push_back(set);
    }
    Process p(argv);
    ASSERT_EQ(p.wait(milliseconds(120000)), 0) << p.output();
    EXPECT_GT(json_number(read_text(out / "metrics.json"), "hil_deadline_misses"), 0.0);
    if (quiet) EXPECT_EQ(p.output(), "");
    else EXPECT_NE(p.output().find("hil pacer: deadline missed at tick "), std::string::npos) << p.output();
  }
}

}  // namespace
}  // namespace trackbench
