// A seeded random-bytes test of the decoder that runs in every build (the libFuzzer target in
// fuzz/hil_decode.cpp goes further when built with clang). Bounded: a fixed number of datagrams.
// Properties: decode never crashes or overreads (ASan/UBSan builds check the reads), and
// whatever it accepts re-encodes to exactly the bytes it was given.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "hil/protocol.h"

namespace trackbench::hil {
namespace {

void check_properties(const std::uint8_t* data, std::size_t size) {
  const Decoded d = decode(data, size);
  (void)describe(d);
  if (!d.ok()) return;
  const Datagram again = encode(d.message.header.sequence, d.message.header.sender_time_s,
                                d.message.payload, d.tag);
  ASSERT_EQ(again.size, size);
  ASSERT_TRUE(std::equal(again.data(), again.data() + size, data));
}

Datagram valid(std::mt19937_64& rng) {
  const auto pick = rng() % 10;
  const auto real = [&] { return static_cast<double>(static_cast<std::int64_t>(rng() % 2000001) - 1000000) / 1000.0; };
  const auto seq = static_cast<std::uint32_t>(rng());
  switch (pick) {
    case 0: return encode(seq, real(), StateMessage{real(), {real(), real(), real()}, {real(), real(), real()}, {real(), real()}, {real(), real()}});
    case 1: return encode(seq, real(), WheelCommandMessage{seq, CommandKind::kWheelSpeeds, real(), real()});
    case 2: return encode(seq, real(), EncoderMessage{seq, 2048, 5, -5, {real(), real()}, {real(), real(), real()}});
    case 3: return encode(seq, real(), HeartbeatMessage{ArmState::kArmed, 0});
    case 4: return encode(seq, real(), ArmMessage{seq, 0.05});
    case 5: return encode(seq, real(), DisarmMessage{seq, 0});
    case 6: return encode(seq, real(), HelloMessage{seq, {}});
    case 7: return encode(seq, real(), ChallengeMessage{seq, kChallengeKeyRequired, {}});
    case 8: return encode(seq, real(), BusyMessage{seq, 0x7F000001u, 47810});
    default: return encode(seq, real(), AckMessage{MessageType::kArm, seq, seq, AckResult::kAccepted, seq});
  }
}

void fix_crc(std::vector<std::uint8_t>& b) {
  if (b.size() < kCrcSize) return;
  const std::uint32_t crc = crc32_of(b.data(), b.size() - kCrcSize);
  for (std::size_t i = 0; i < 4; ++i) b[b.size() - 4 + i] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
}

TEST(HilDecoderRandom, SurvivesTwoHundredThousandRandomDatagrams) {
  std::mt19937_64 rng(20240501);
  std::vector<std::uint8_t> buf;
  for (int i = 0; i < 200000; ++i) {
    const std::size_t n = rng() % 160;  // covers short, every valid size, and long
    buf.resize(n);
    for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
    // Half of them get a valid magic and version, so the deeper checks are exercised too.
    if (n >= 8 && (i & 1)) {
      const std::uint8_t head[] = {0x54, 0x42, 0x48, 0x4C, 0x00, 0x02};
      std::copy(std::begin(head), std::end(head), buf.begin());
      if (i & 2) fix_crc(buf);
    }
    check_properties(buf.data(), buf.size());
    if (HasFatalFailure()) return;
  }
}

TEST(HilDecoderRandom, SurvivesMutationsOfValidDatagrams) {
  std::mt19937_64 rng(777);
  int accepted = 0, bad_value = 0;
  std::vector<std::uint8_t> buf;
  for (int i = 0; i < 100000; ++i) {
    const Datagram d = valid(rng);
    buf.assign(d.data(), d.data() + d.size);
    switch (rng() % 4) {
      case 0: buf[rng() % buf.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8)); break;
      case 1: buf.resize(rng() % buf.size()); break;
      case 2: buf.push_back(static_cast<std::uint8_t>(rng())); break;
      default: buf[kHeaderSize + rng() % (buf.size() - kHeaderSize)] = static_cast<std::uint8_t>(rng()); break;
    }
    if (rng() % 2) fix_crc(buf);  // with a right CRC the payload checks are what stands guard
    const Decoded r = decode(buf.data(), buf.size());
    accepted += r.ok();
    bad_value += r.status == DecodeStatus::kBadValue;
    check_properties(buf.data(), buf.size());
    if (HasFatalFailure()) return;
  }
  // Sanity that the mutations reach the payload checks and beyond.
  EXPECT_GT(accepted, 1000);
  EXPECT_GT(bad_value, 100);
}

}  // namespace
}  // namespace trackbench::hil
