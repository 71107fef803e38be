// Writes the seed corpus of the hil_decode fuzz target (fuzz/corpus/hil_decode/): one valid
// datagram of each message type, from the encoder. Run again after a protocol change:
//   g++ -std=c++17 -I. fuzz/hil_seeds.cpp build/hil/libtrackbench_hil.a -lz -lcrypto -o /tmp/hil_seeds
//   /tmp/hil_seeds fuzz/corpus/hil_decode
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "hil/protocol.h"

int main(int argc, char** argv) {
  using namespace trackbench::hil;
  if (argc != 2) {
    std::fprintf(stderr, "usage: hil_seeds DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  const auto write = [&](const std::string& name, const Datagram& d) {
    std::ofstream(dir + "/" + name, std::ios::binary).write(reinterpret_cast<const char*>(d.data()), d.size);
  };
  const double nan = std::nan("");
  write("state", encode(7, 1.25, StateMessage{0.5, {1.0, 0.0, 0.1}, {1.0, 0.05, 1.57}, {0.03, 0.03}, {4.9, 5.1}}));
  write("wheel_command_speeds", encode(8, 1.26, WheelCommandMessage{7, CommandKind::kWheelSpeeds, 5.0, 5.2}));
  write("wheel_command_inputs", encode(9, 1.27, WheelCommandMessage{8, CommandKind::kMotorInputs, -3.0, 3.0}));
  write("encoder", encode(10, 1.28, EncoderMessage{9, 2048, 1000, -1000, {4.9, 5.1}, {1.0, 0.0, 0.1}}));
  write("encoder_no_odometry", encode(11, 1.29, EncoderMessage{9, 0, 0, 0, {4.9, 5.1}, {nan, nan, nan}}));
  write("heartbeat", encode(12, 1.30, HeartbeatMessage{ArmState::kArmed, 0}));
  write("heartbeat_faulted", encode(13, 1.31, HeartbeatMessage{ArmState::kFaulted, 1}));
  write("arm", encode(1, 0.0, ArmMessage{0x1234, 0.05}));
  write("disarm", encode(14, 1.32, DisarmMessage{0x1234, 0}));
  write("ack", encode(2, 0.01, AckMessage{MessageType::kArm, 1, 0x1234, AckResult::kAccepted, 0}));
  write("ack_disarm_received", encode(3, 0.02, AckMessage{MessageType::kDisarm, 15, 0x1234, AckResult::kAccepted, 501}));
  write("ack_not_authenticated",
        encode(4, 0.03, AckMessage{MessageType::kArm, 1, 0x1234, AckResult::kRefusedNotAuthenticated, 0}));
  Nonce nonce{};
  for (std::size_t i = 0; i < nonce.size(); ++i) nonce[i] = static_cast<std::uint8_t>(0xA0 + i);
  write("hello", encode(1, 0.0, HelloMessage{0x1234, nonce}));
  write("challenge", encode(1, 0.0, ChallengeMessage{0x1234, kChallengeKeyRequired, nonce}));
  write("challenge_no_key", encode(1, 0.0, ChallengeMessage{0x1234, 0, nonce}));
  write("busy", encode(5, 0.0, BusyMessage{0x1234, 0x7F000001u, 40123}));
  // One datagram of a session, with its tag (the docs' example key and nonces).
  SharedKey key;
  for (int i = 0; i < 32; ++i) key.bytes.push_back(static_cast<std::uint8_t>(i));
  Nonce board{};
  for (std::size_t i = 0; i < board.size(); ++i) board[i] = static_cast<std::uint8_t>(0xB0 + i);
  const SessionKey session = derive_session_key(key, nonce, board);
  WheelCommandMessage tagged{7, CommandKind::kMotorInputs, 1.0, -2.5};
  tagged.received = 3;
  write("wheel_command_tagged", encode(0x01020304u, 0.5, tagged, &session));
  return 0;
}
