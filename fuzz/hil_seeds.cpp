// Writes the seed corpus of the hil_decode fuzz target (fuzz/corpus/hil_decode/): one valid
// datagram of each message type, from the encoder. Run again after a protocol change:
//   g++ -std=c++17 -I. fuzz/hil_seeds.cpp build/hil/libtrackbench_hil.a -lz -o /tmp/hil_seeds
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
  write("ack", encode(2, 0.01, AckMessage{MessageType::kArm, 1, 0x1234, AckResult::kAccepted}));
  return 0;
}
