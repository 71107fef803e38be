// The wire format: round trips, the exact big-endian layout, and every way a datagram is refused.
#include "hil/protocol.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "hil/link.h"

namespace trackbench::hil {
namespace {

Payload sample(MessageType type) {
  switch (type) {
    case MessageType::kState: {
      StateMessage m;
      m.t_s = 12.34;
      m.pose = {1.0, -2.0, 0.3};
      m.reference = {1.5, -1.5, -3.1};
      m.reference_twist = {0.031, 0.0314};
      m.measured = {0.5, 0.6};
      return m;
    }
    case MessageType::kWheelCommand: return WheelCommandMessage{42, CommandKind::kMotorInputs, 1.25, -0.75};
    case MessageType::kEncoder: {
      EncoderMessage m;
      m.ack_sequence = 9;
      m.counts_per_rev = 2048;
      m.left_counts = -123456;
      m.right_counts = 2147483647;
      m.speeds = {4.9, 5.1};
      m.odometry = {0.1, 0.2, 0.3};
      m.received = 4000000000u;
      return m;
    }
    case MessageType::kHeartbeat: return HeartbeatMessage{ArmState::kFaulted, 1};
    case MessageType::kArm: return ArmMessage{77, 0.05};
    case MessageType::kDisarm: return DisarmMessage{78, 1};
    case MessageType::kAck: return AckMessage{MessageType::kDisarm, 1234, 78, AckResult::kAccepted, 501};
    case MessageType::kHello: {
      HelloMessage m{79, {}};
      for (std::size_t i = 0; i < m.nonce.size(); ++i) m.nonce[i] = static_cast<std::uint8_t>(0xA0 + i);
      return m;
    }
    case MessageType::kChallenge: {
      ChallengeMessage m{79, kChallengeKeyRequired, {}};
      for (std::size_t i = 0; i < m.nonce.size(); ++i) m.nonce[i] = static_cast<std::uint8_t>(0xB0 + i);
      return m;
    }
    case MessageType::kBusy: return BusyMessage{79, 0x7F000001u, 40123};
  }
  return HeartbeatMessage{};
}

const std::vector<MessageType> kAllTypes = {
    MessageType::kState, MessageType::kWheelCommand, MessageType::kEncoder, MessageType::kHeartbeat,
    MessageType::kArm,   MessageType::kDisarm,       MessageType::kAck,     MessageType::kHello,
    MessageType::kChallenge, MessageType::kBusy};

TEST(HilProtocol, EveryMessageRoundTripsBitExactly) {
  for (const MessageType type : kAllTypes) {
    SCOPED_TRACE(to_string(type));
    const Payload p = sample(type);
    const Datagram d = encode(0xFFFFFFF0u, 3.5, p);
    ASSERT_EQ(d.size, datagram_size(type));
    const Decoded back = decode(d.data(), d.size);
    ASSERT_TRUE(back.ok()) << describe(back);
    EXPECT_EQ(back.message.header.type, type);
    EXPECT_EQ(back.message.header.sequence, 0xFFFFFFF0u);
    EXPECT_EQ(back.message.header.sender_time_s, 3.5);
    // Re-encoding the decoded payload gives the same bytes: every field survived exactly.
    const Datagram again = encode(0xFFFFFFF0u, 3.5, back.message.payload);
    ASSERT_EQ(again.size, d.size);
    EXPECT_EQ(std::vector<std::uint8_t>(again.data(), again.data() + again.size),
              std::vector<std::uint8_t>(d.data(), d.data() + d.size));
  }
}

TEST(HilProtocol, StateFieldsComeBackInTheirPlaces) {
  const Decoded back = [] {
    const Datagram d = encode(1, 0.0, sample(MessageType::kState));
    return decode(d.data(), d.size);
  }();
  ASSERT_TRUE(back.ok());
  const auto& s = std::get<StateMessage>(back.message.payload);
  EXPECT_EQ(s.t_s, 12.34);
  EXPECT_EQ(s.pose.y, -2.0);
  EXPECT_EQ(s.reference.theta, -3.1);
  EXPECT_EQ(s.reference_twist.omega, 0.0314);
  EXPECT_EQ(s.measured.right, 0.6);
}

TEST(HilProtocol, SizesMatchTheDocumentedLayouts) {
  // docs/hil-protocol.md: 20-byte header + payload + 16-byte tag + 4-byte CRC.
  EXPECT_EQ(datagram_size(MessageType::kState), 20u + 88u + 20u);
  EXPECT_EQ(datagram_size(MessageType::kWheelCommand), 20u + 28u + 20u);
  EXPECT_EQ(datagram_size(MessageType::kEncoder), 20u + 60u + 20u);
  EXPECT_EQ(datagram_size(MessageType::kHeartbeat), 20u + 8u + 20u);
  EXPECT_EQ(datagram_size(MessageType::kArm), 20u + 12u + 20u);
  EXPECT_EQ(datagram_size(MessageType::kDisarm), 20u + 8u + 20u);
  EXPECT_EQ(datagram_size(MessageType::kAck), 20u + 20u + 20u);
  EXPECT_EQ(datagram_size(MessageType::kHello), 20u + 20u + 20u);
  EXPECT_EQ(datagram_size(MessageType::kChallenge), 20u + 24u + 20u);
  EXPECT_EQ(datagram_size(MessageType::kBusy), 20u + 12u + 20u);
  EXPECT_EQ(kMaxDatagramSize, datagram_size(MessageType::kState));
}

// The docs' worked example: shared key 00 01 .. 1F, testbed nonce A0 .. AF, board nonce B0 .. BF.
SessionKey example_session_key() {
  SharedKey key;
  for (int i = 0; i < 32; ++i) key.bytes.push_back(static_cast<std::uint8_t>(i));
  Nonce testbed{}, board{};
  for (std::size_t i = 0; i < kNonceSize; ++i) {
    testbed[i] = static_cast<std::uint8_t>(0xA0 + i);
    board[i] = static_cast<std::uint8_t>(0xB0 + i);
  }
  return derive_session_key(key, testbed, board);
}

TEST(HilProtocol, WheelCommandBytesAreBigEndianAsWrittenByHand) {
  const SessionKey key = example_session_key();
  WheelCommandMessage c{7, CommandKind::kMotorInputs, 1.0, -2.5};
  c.received = 3;
  const Datagram d = encode(0x01020304u, 0.5, c, &key);
  // Written out by hand from IEEE 754 and the layout table; the session key, tag and CRC were
  // computed independently (Python's hmac, hashlib and zlib: session key
  // HMAC-SHA256(key, b"TBHL session v2" + testbed nonce + board nonce) = c1 77 04 03 ..., tag
  // the first 16 bytes of HMAC-SHA256(session key, bytes 0..47), CRC zlib.crc32 of bytes 0..63).
  const std::vector<std::uint8_t> expected = {
      0x54, 0x42, 0x48, 0x4C,                          // magic "TBHL"
      0x00, 0x02,                                      // version 2
      0x00, 0x02,                                      // type 2 = WHEEL_COMMAND
      0x01, 0x02, 0x03, 0x04,                          // sequence
      0x3F, 0xE0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // sender time 0.5 s
      0x00, 0x00, 0x00, 0x07,                          // ack_sequence 7
      0x00, 0x00, 0x00, 0x01,                          // kind 1 = motor inputs
      0x00, 0x00, 0x00, 0x03,                          // received 3
      0x3F, 0xF0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // left 1.0
      0xC0, 0x04, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // right -2.5
      0xE2, 0x42, 0x74, 0x38, 0xA9, 0xEF, 0x50, 0xE8,  // tag, HMAC-SHA256 truncated
      0x9B, 0x24, 0x29, 0xC3, 0xC5, 0x7A, 0x85, 0x78,
      0x81, 0x37, 0xE1, 0x87,                          // CRC-32, big-endian
  };
  EXPECT_EQ(std::vector<std::uint8_t>(d.data(), d.data() + d.size), expected);
  EXPECT_TRUE(verify_datagram_tag(key, d.data(), d.size));
}

TEST(HilProtocol, ADatagramTaggedWithAnotherSessionsKeyFailsVerification) {
  const SessionKey key = example_session_key();
  SessionKey other = key;
  other.bytes[0] ^= 1;
  const Datagram d = encode(9, 0.0, sample(MessageType::kDisarm), &key);
  EXPECT_TRUE(decode(d.data(), d.size).ok());  // well formed: the CRC does not know the key
  EXPECT_FALSE(verify_datagram_tag(other, d.data(), d.size));
  const Datagram untagged = encode(9, 0.0, sample(MessageType::kDisarm));
  EXPECT_FALSE(verify_datagram_tag(key, untagged.data(), untagged.size));
}

TEST(HilProtocol, AKeyFileWithAShortKeyOrAStrayCharacterIsRefusedNamingTheLine) {
  EXPECT_EQ(parse_key_text("# board 3\n" + std::string(64, 'a') + "\n", "k").bytes.size(), 32u);
  try {
    parse_key_text("# comment\n0123456789abcdef\n", "board.key");
    ADD_FAILURE() << "a 16-digit key was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "board.key:2: expected 32 to 128 hex digits (an even number: a 16- to 64-byte key), got 16");
  }
  try {
    parse_key_text(std::string(31, 'a') + "g\n", "board.key");
    ADD_FAILURE() << "a non-hex digit was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "board.key:1: expected hex digits, got 'g' at column 32");
  }
}

TEST(HilProtocol, Crc32IsTheStandardIeeeCrc) {
  // The CRC-32 check value of "123456789" in every catalogue (poly 0x04C11DB7, reflected).
  const char* text = "123456789";
  EXPECT_EQ(crc32_of(reinterpret_cast<const std::uint8_t*>(text), 9), 0xCBF43926u);
}

Datagram with_crc_fixed(Datagram d) {
  const std::uint32_t crc = crc32_of(d.data(), d.size - 4);
  for (int i = 0; i < 4; ++i) d.bytes[d.size - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
  return d;
}

TEST(HilProtocol, RejectsADatagramWithAWrongCrc) {
  Datagram d = encode(1, 0.0, sample(MessageType::kState));
  d.bytes[40] ^= 0x10;
  EXPECT_EQ(decode(d.data(), d.size).status, DecodeStatus::kBadCrc);
}

TEST(HilProtocol, RefusesAPeerOfAnotherVersionWithAClearMessage) {
  Datagram d = encode(1, 0.0, sample(MessageType::kHeartbeat));
  d.bytes[5] = 1;  // version 1: a peer that predates session keys
  d = with_crc_fixed(d);
  const Decoded r = decode(d.data(), d.size);
  EXPECT_EQ(r.status, DecodeStatus::kBadVersion);
  EXPECT_EQ(r.peer_version, 1);
  EXPECT_EQ(describe(r), "bad version: the peer speaks trackbench HIL protocol version 1, this build speaks version 2: refused");
  EXPECT_NE(describe(r).find("refused"), std::string::npos);
}

TEST(HilProtocol, RejectsShortDatagramsOfEverySize) {
  const Datagram d = encode(1, 0.0, sample(MessageType::kState));
  for (std::size_t n = 0; n < d.size; ++n) {
    const Decoded r = decode(d.data(), n);
    EXPECT_NE(r.status, DecodeStatus::kOk) << n;
    if (n < kHeaderSize + kCrcSize) {
      EXPECT_EQ(r.status, DecodeStatus::kBadSize) << n;
    }
  }
  EXPECT_EQ(decode(nullptr, 0).status, DecodeStatus::kBadSize);
}

TEST(HilProtocol, RejectsLongDatagrams) {
  // A heartbeat with 4 extra bytes and a CRC that covers them: only the size is wrong.
  Datagram d = encode(1, 0.0, sample(MessageType::kHeartbeat));
  d.size += 4;
  d = with_crc_fixed(d);
  const Decoded r = decode(d.data(), d.size);
  EXPECT_EQ(r.status, DecodeStatus::kBadSize);
  EXPECT_EQ(r.expected_size, datagram_size(MessageType::kHeartbeat));
  std::vector<std::uint8_t> huge(2000, 0x54);
  EXPECT_EQ(decode(huge.data(), huge.size()).status, DecodeStatus::kBadSize);
  EXPECT_EQ(oversized(70000).status, DecodeStatus::kBadSize);
}

TEST(HilProtocol, RejectsBadMagicUnknownTypeAndBadValues) {
  Datagram d = encode(1, 0.0, sample(MessageType::kHeartbeat));
  d.bytes[0] = 'X';
  EXPECT_EQ(decode(d.data(), d.size).status, DecodeStatus::kBadMagic);

  d = encode(1, 0.0, sample(MessageType::kHeartbeat));
  d.bytes[7] = 99;
  d = with_crc_fixed(d);
  EXPECT_EQ(decode(d.data(), d.size).status, DecodeStatus::kUnknownType);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  d = encode(1, 0.0, WheelCommandMessage{1, CommandKind::kWheelSpeeds, nan, 0.0});
  EXPECT_EQ(decode(d.data(), d.size).status, DecodeStatus::kBadValue);
  d = encode(1, 0.0, WheelCommandMessage{1, CommandKind::kWheelSpeeds, 1.0, 0.0});
  d.bytes[27] = 5;  // kind 5 does not exist
  d = with_crc_fixed(d);
  EXPECT_EQ(decode(d.data(), d.size).status, DecodeStatus::kBadValue);
}

TEST(HilProtocol, EncoderWithoutOdometryCarriesNaNAndDecodes) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EncoderMessage e = std::get<EncoderMessage>(sample(MessageType::kEncoder));
  e.odometry = {nan, nan, nan};
  const Datagram d = encode(3, 1.0, e);
  const Decoded r = decode(d.data(), d.size);
  ASSERT_TRUE(r.ok()) << describe(r);
  const auto& back = std::get<EncoderMessage>(r.message.payload);
  EXPECT_FALSE(back.has_odometry());
  EXPECT_TRUE(std::isnan(back.odometry.x));
  EXPECT_EQ(back.left_counts, -123456);
  EXPECT_TRUE(std::get<EncoderMessage>(sample(MessageType::kEncoder)).has_odometry());
}

TEST(HilProtocol, RejectedDatagramsAreCountedByTheSupervisor) {
  LinkConfig c;
  c.peer = Endpoint{0x7F000001u, 5000};
  LinkSupervisor link(c);
  Datagram bad_crc = encode(1, 0.0, sample(MessageType::kHeartbeat));
  bad_crc.bytes[21] ^= 1;
  Datagram other_version = encode(2, 0.0, sample(MessageType::kHeartbeat));
  other_version.bytes[5] = 3;
  other_version = with_crc_fixed(other_version);
  const Datagram good = encode(3, 0.0, sample(MessageType::kHeartbeat));
  link.on_datagram(c.peer, decode(bad_crc.data(), bad_crc.size), 0.0);
  link.on_datagram(c.peer, decode(other_version.data(), other_version.size), 0.0);
  link.on_datagram(c.peer, decode(good.data(), 5), 0.0);         // short
  link.on_datagram(c.peer, oversized(1500), 0.0);                 // long
  link.on_datagram(c.peer, decode(good.data(), good.size), 0.0);  // fine
  const LinkStats s = link.stats();
  EXPECT_EQ(s.packets_received, 5u);
  EXPECT_EQ(s.malformed, 4u);
  EXPECT_EQ(s.version_mismatch, 1u);
  EXPECT_EQ(s.peer_version, 3);
  EXPECT_EQ(s.packets_accepted, 1u);
}

}  // namespace
}  // namespace trackbench::hil
