// The trackbench HIL wire protocol: fixed-size UDP datagrams, big-endian (LabVIEW's Flatten To
// String default), a 20-byte header, a payload of plain numbers, a 16-byte HMAC tag (hil/auth.h;
// zero outside an authenticated session) and a CRC-32 at the end.
// docs/hil-protocol.md is the reference for the LabVIEW side; the offsets there and here must
// agree (tests/hil/protocol_test.cpp checks a datagram byte by byte).
//
// Pure value code: no sockets, no clock. decode() never throws and never reads past `size`.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>

#include "core/types.h"
#include "hil/auth.h"

namespace trackbench::hil {

// "TBHL" in ASCII. Magic and version sit at the same offsets in every version of the protocol,
// so a peer of another version is recognised and refused instead of being half understood.
inline constexpr std::uint32_t kMagic = 0x5442484Cu;
inline constexpr std::uint16_t kProtocolVersion = 2;

inline constexpr std::size_t kHeaderSize = 20;  // magic u32, version u16, type u16, seq u32, time f64
inline constexpr std::size_t kCrcSize = 4;
inline constexpr std::size_t kTrailerSize = 16 + kCrcSize;  // HMAC tag, then CRC
inline constexpr std::size_t kMaxDatagramSize = 128;  // the largest message (STATE)

enum class MessageType : std::uint16_t {
  kState = 1,         // testbed -> board (controller_on_board)
  kWheelCommand = 2,  // board -> testbed (controller_on_board), testbed -> board (plant_on_board)
  kEncoder = 3,       // board -> testbed (plant_on_board)
  kHeartbeat = 4,     // either way
  kArm = 5,           // testbed -> board
  kDisarm = 6,        // testbed -> board
  kAck = 7,           // board -> testbed, answers ARM and DISARM
  kHello = 8,         // testbed -> board: asks for a session (and the board's nonce)
  kChallenge = 9,     // board -> testbed: the board's nonce for this handshake
  kBusy = 10,         // board -> testbed: another testbed's session is live
};
inline constexpr std::uint16_t kMaxMessageType = 10;
const char* to_string(MessageType type);
// Total datagram size of a message type (header + payload + CRC), 0 for an unknown type.
std::size_t datagram_size(MessageType type);

// What a WHEEL_COMMAND's two numbers mean.
enum class CommandKind : std::uint32_t {
  kWheelSpeeds = 0,  // desired wheel speeds [rad/s]: the receiver's wheel-speed loop follows them
  kMotorInputs = 1,  // motor inputs u (the paper's U1, U2, a normalised voltage in rad/s)
};

// The sender's arm state, reported in HEARTBEAT.
enum class ArmState : std::uint32_t { kDisarmed = 0, kArmed = 1, kFaulted = 2 };

enum class AckResult : std::uint32_t {
  kAccepted = 0,
  kRefusedBadTimeout = 1,  // ARM asked for a watchdog timeout the board cannot honour
  kRefusedNotAuthenticated = 2,  // ARM without a valid tag (wrong key, no key, or no CHALLENGE)
};

struct Header {
  std::uint16_t version = kProtocolVersion;
  MessageType type = MessageType::kHeartbeat;
  std::uint32_t sequence = 0;  // one counter per sender, over all message types, +1 per datagram
  double sender_time_s = 0.0;  // sender's monotonic clock [s]; informative, never compared across peers
};

// Everything the board's controller needs for one tick (the controller's Observation).
struct StateMessage {
  double t_s = 0.0;  // simulation time of the tick [s]
  Pose2 pose;        // measured pose [m, m, rad]
  Pose2 reference;   // reference point and heading at t [m, m, rad]
  Twist2 reference_twist;  // v_r [m/s], omega_r [rad/s]
  WheelSpeeds measured;    // measured wheel speeds [rad/s]
};

struct WheelCommandMessage {
  std::uint32_t ack_sequence = 0;  // sequence of the STATE (or ENCODER) this answers, 0: none
  CommandKind kind = CommandKind::kWheelSpeeds;
  double left = 0.0;   // [rad/s] (see kind)
  double right = 0.0;  // [rad/s] (see kind)
  // board -> testbed: the STATEs the board accepted this session; testbed -> board: 0. (Last
  // here; on the wire it follows `kind`, see docs/hil-protocol.md.)
  std::uint32_t received = 0;
};

// What the real robot's board reads back: encoder counts, wheel speeds and, if it has one, its
// odometry pose (NaN in all three fields: no odometry on the board).
struct EncoderMessage {
  std::uint32_t ack_sequence = 0;    // last WHEEL_COMMAND the board had applied, 0: none
  std::uint32_t counts_per_rev = 0;  // encoder counts per wheel revolution, 0: counts not used
  std::int32_t left_counts = 0;      // cumulative, wraps at 2^31
  std::int32_t right_counts = 0;
  WheelSpeeds speeds;  // [rad/s]
  Pose2 odometry;      // [m, m, rad], NaN: none
  // WHEEL_COMMANDs the board accepted this session (on the wire after counts_per_rev).
  std::uint32_t received = 0;
  bool has_odometry() const;
};

struct HeartbeatMessage {
  ArmState state = ArmState::kDisarmed;
  std::uint32_t fault_flags = 0;  // bit 0: watchdog tripped
};

struct ArmMessage {
  std::uint32_t token = 0;           // echoed in the ACK
  double watchdog_timeout_s = 0.05;  // the board's own watchdog on the commands it receives
};

struct DisarmMessage {
  std::uint32_t token = 0;
  std::uint32_t reason = 0;  // 0: end of run, 1: testbed fault
};

struct AckMessage {
  MessageType acked_type = MessageType::kArm;
  std::uint32_t acked_sequence = 0;
  std::uint32_t token = 0;
  AckResult result = AckResult::kAccepted;
  // The testbed datagrams (WHEEL_COMMAND or STATE) the board accepted this session, as of this
  // ACK: the DISARM's ACK gives the session's total.
  std::uint32_t received = 0;
};

// Testbed -> board, first of the arm handshake (HELLO, CHALLENGE, ARM, ACK).
struct HelloMessage {
  std::uint32_t token = 0;  // echoed in the CHALLENGE or BUSY
  Nonce nonce{};            // the testbed's, fresh for each handshake
};

inline constexpr std::uint32_t kChallengeKeyRequired = 1;  // CHALLENGE flags bit 0

struct ChallengeMessage {
  std::uint32_t token = 0;
  std::uint32_t flags = 0;  // bit 0: the board has a key and accepts only authenticated ARMs
  Nonce nonce{};            // the board's, fresh for each HELLO
};

// The board's answer to a HELLO or ARM while another testbed's session is live.
struct BusyMessage {
  std::uint32_t token = 0;
  std::uint32_t session_address = 0;  // the live session's testbed, IPv4 (host order on the wire: big-endian)
  std::uint32_t session_port = 0;
};

using Payload = std::variant<StateMessage, WheelCommandMessage, EncoderMessage, HeartbeatMessage,
                             ArmMessage, DisarmMessage, AckMessage, HelloMessage, ChallengeMessage,
                             BusyMessage>;
MessageType type_of(const Payload& payload);

struct Message {
  Header header;
  Payload payload;
};

// A datagram on the stack: no allocation on the hot path.
struct Datagram {
  std::array<std::uint8_t, kMaxDatagramSize> bytes{};
  std::size_t size = 0;
  const std::uint8_t* data() const { return bytes.data(); }
};

// The header's type and version are filled in from the payload and kProtocolVersion. With a
// session key the tag is HMAC-SHA256(key, header and payload) truncated; without, 16 zero bytes.
Datagram encode(std::uint32_t sequence, double sender_time_s, const Payload& payload,
                const SessionKey* key = nullptr);
// The same with a given tag written verbatim (a decoded datagram's, to re-encode it exactly).
Datagram encode(std::uint32_t sequence, double sender_time_s, const Payload& payload, const Tag& tag);
// Must a datagram of this message carry a valid tag in an authenticated session? All do but the
// handshake's unauthenticated steps (HELLO, CHALLENGE, BUSY) and a refusing ACK (a board that
// refuses may not hold the testbed's key).
bool needs_tag(const Message& message);

enum class DecodeStatus : std::uint8_t {
  kOk,
  kBadSize,      // shorter than a header + CRC, or not the size of its type
  kBadMagic,
  kBadVersion,   // a peer of another protocol version: refused
  kBadCrc,
  kUnknownType,
  kBadValue,     // an enum out of range, or a number that must be finite is not
};
const char* to_string(DecodeStatus status);

struct Decoded {
  DecodeStatus status = DecodeStatus::kBadSize;
  Message message;                 // valid only when status == kOk
  std::size_t size = 0;            // bytes received
  std::size_t expected_size = 0;   // for kBadSize when the type was known
  std::uint16_t peer_version = 0;  // the version field, when magic matched
  std::uint16_t raw_type = 0;      // the type field, when the version matched
  Tag tag{};                       // the tag as received (checked by verify_datagram_tag, not here)
  bool ok() const { return status == DecodeStatus::kOk; }
};

// Decodes one datagram of `size` bytes. Never throws, never reads past data[size - 1].
Decoded decode(const std::uint8_t* data, std::size_t size) noexcept;
// The result for a datagram too long for the receive buffer (it was truncated on receipt).
Decoded oversized(std::size_t size) noexcept;
// One line for logs: "bad version: the peer speaks trackbench HIL protocol 2, this testbed 1: refused".
std::string describe(const Decoded& decoded);

// CRC-32 as used by the protocol (zlib's crc32: IEEE 802.3, reflected, init and final xor
// 0xFFFFFFFF), over data[0 .. size-1].
std::uint32_t crc32_of(const std::uint8_t* data, std::size_t size) noexcept;

}  // namespace trackbench::hil
