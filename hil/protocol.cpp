#include "hil/protocol.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace trackbench::hil {

namespace {

// Payload sizes; the offsets of each field are in docs/hil-protocol.md.
constexpr std::size_t kStatePayload = 11 * 8;  // t, pose 3, reference 3, v_r, omega_r, wheels 2
constexpr std::size_t kWheelCommandPayload = 3 * 4 + 2 * 8;
constexpr std::size_t kEncoderPayload = 5 * 4 + 5 * 8;
constexpr std::size_t kHeartbeatPayload = 4 + 4;
constexpr std::size_t kArmPayload = 4 + 8;
constexpr std::size_t kDisarmPayload = 4 + 4;
constexpr std::size_t kAckPayload = 5 * 4;
constexpr std::size_t kHelloPayload = 4 + kNonceSize;
constexpr std::size_t kChallengePayload = 4 + 4 + kNonceSize;
constexpr std::size_t kBusyPayload = 3 * 4;
static_assert(kTrailerSize == kTagSize + kCrcSize, "the trailer is the tag and the CRC");
static_assert(kHeaderSize + kStatePayload + kTrailerSize == kMaxDatagramSize,
              "STATE is the largest message; kMaxDatagramSize must follow it");

// Big-endian writer into a fixed buffer. Sizes are compile-time facts of each message, so a
// write past the end is a programming error caught by the final size check in encode().
class Writer {
 public:
  explicit Writer(Datagram& d) : d_(d) {}
  void u16(std::uint16_t v) {
    put(static_cast<std::uint8_t>(v >> 8));
    put(static_cast<std::uint8_t>(v));
  }
  void u32(std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) put(static_cast<std::uint8_t>(v >> shift));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  template <std::size_t N>
  void bytes(const std::array<std::uint8_t, N>& b) {
    for (auto x : b) put(x);
  }
  // IEEE 754 binary64, most significant byte first: LabVIEW's DBL flattened big-endian.
  void f64(double v) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    for (int shift = 56; shift >= 0; shift -= 8) put(static_cast<std::uint8_t>(bits >> shift));
  }

 private:
  void put(std::uint8_t b) {
    if (d_.size < d_.bytes.size()) d_.bytes[d_.size] = b;
    ++d_.size;  // an overrun shows up as a size mismatch, never as a write out of bounds
  }
  Datagram& d_;
};

// Big-endian reader over a span whose length the caller has already checked against the
// message's fixed size; every read is still bounds-checked so a logic slip cannot overread.
class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size, std::size_t offset)
      : data_(data), size_(size), pos_(offset) {}
  std::uint16_t u16() {
    std::uint16_t v = 0;
    for (int i = 0; i < 2; ++i) v = static_cast<std::uint16_t>((v << 8) | get());
    return v;
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | get();
    return v;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  template <std::size_t N>
  std::array<std::uint8_t, N> bytes() {
    std::array<std::uint8_t, N> b{};
    for (auto& x : b) x = get();
    return b;
  }
  double f64() {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits = (bits << 8) | get();
    double v = 0.0;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }

 private:
  std::uint8_t get() { return pos_ < size_ ? data_[pos_++] : 0; }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_;
};

void write_pose(Writer& w, const Pose2& p) {
  w.f64(p.x);
  w.f64(p.y);
  w.f64(p.theta);
}

Pose2 read_pose(Reader& r) {
  Pose2 p;
  p.x = r.f64();
  p.y = r.f64();
  p.theta = r.f64();
  return p;
}

struct PayloadWriter {
  Writer& w;
  void operator()(const StateMessage& m) const {
    w.f64(m.t_s);
    write_pose(w, m.pose);
    write_pose(w, m.reference);
    w.f64(m.reference_twist.v);
    w.f64(m.reference_twist.omega);
    w.f64(m.measured.left);
    w.f64(m.measured.right);
  }
  void operator()(const WheelCommandMessage& m) const {
    w.u32(m.ack_sequence);
    w.u32(static_cast<std::uint32_t>(m.kind));
    w.u32(m.received);
    w.f64(m.left);
    w.f64(m.right);
  }
  void operator()(const EncoderMessage& m) const {
    w.u32(m.ack_sequence);
    w.u32(m.counts_per_rev);
    w.u32(m.received);
    w.i32(m.left_counts);
    w.i32(m.right_counts);
    w.f64(m.speeds.left);
    w.f64(m.speeds.right);
    write_pose(w, m.odometry);
  }
  void operator()(const HeartbeatMessage& m) const {
    w.u32(static_cast<std::uint32_t>(m.state));
    w.u32(m.fault_flags);
  }
  void operator()(const ArmMessage& m) const {
    w.u32(m.token);
    w.f64(m.watchdog_timeout_s);
  }
  void operator()(const DisarmMessage& m) const {
    w.u32(m.token);
    w.u32(m.reason);
  }
  void operator()(const AckMessage& m) const {
    w.u32(static_cast<std::uint32_t>(m.acked_type));
    w.u32(m.acked_sequence);
    w.u32(m.token);
    w.u32(static_cast<std::uint32_t>(m.result));
    w.u32(m.received);
  }
  void operator()(const HelloMessage& m) const {
    w.u32(m.token);
    w.bytes(m.nonce);
  }
  void operator()(const ChallengeMessage& m) const {
    w.u32(m.token);
    w.u32(m.flags);
    w.bytes(m.nonce);
  }
  void operator()(const BusyMessage& m) const {
    w.u32(m.token);
    w.u32(m.session_address);
    w.u32(m.session_port);
  }
};

bool finite(double v) { return std::isfinite(v); }
bool finite_pose(const Pose2& p) { return finite(p.x) && finite(p.y) && finite(p.theta); }
// Odometry may be "none" (NaN) but never infinite.
bool nan_or_finite(double v) { return std::isnan(v) || std::isfinite(v); }

bool known_type(std::uint16_t raw) { return raw >= 1 && raw <= kMaxMessageType; }

Decoded fail(Decoded d, DecodeStatus s) {
  d.status = s;
  return d;
}

}  // namespace

const char* to_string(MessageType type) {
  switch (type) {
    case MessageType::kState: return "STATE";
    case MessageType::kWheelCommand: return "WHEEL_COMMAND";
    case MessageType::kEncoder: return "ENCODER";
    case MessageType::kHeartbeat: return "HEARTBEAT";
    case MessageType::kArm: return "ARM";
    case MessageType::kDisarm: return "DISARM";
    case MessageType::kAck: return "ACK";
    case MessageType::kHello: return "HELLO";
    case MessageType::kChallenge: return "CHALLENGE";
    case MessageType::kBusy: return "BUSY";
  }
  return "UNKNOWN";
}

std::size_t datagram_size(MessageType type) {
  std::size_t payload = 0;
  switch (type) {
    case MessageType::kState: payload = kStatePayload; break;
    case MessageType::kWheelCommand: payload = kWheelCommandPayload; break;
    case MessageType::kEncoder: payload = kEncoderPayload; break;
    case MessageType::kHeartbeat: payload = kHeartbeatPayload; break;
    case MessageType::kArm: payload = kArmPayload; break;
    case MessageType::kDisarm: payload = kDisarmPayload; break;
    case MessageType::kAck: payload = kAckPayload; break;
    case MessageType::kHello: payload = kHelloPayload; break;
    case MessageType::kChallenge: payload = kChallengePayload; break;
    case MessageType::kBusy: payload = kBusyPayload; break;
    default: return 0;
  }
  return kHeaderSize + payload + kTrailerSize;
}

const char* to_string(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kBadSize: return "bad size";
    case DecodeStatus::kBadMagic: return "bad magic";
    case DecodeStatus::kBadVersion: return "bad version";
    case DecodeStatus::kBadCrc: return "bad crc";
    case DecodeStatus::kUnknownType: return "unknown type";
    case DecodeStatus::kBadValue: return "bad value";
  }
  return "?";
}

bool EncoderMessage::has_odometry() const { return finite_pose(odometry); }

MessageType type_of(const Payload& payload) {
  // The variant's alternatives are listed in MessageType order starting at 1.
  return static_cast<MessageType>(payload.index() + 1);
}

std::uint32_t crc32_of(const std::uint8_t* data, std::size_t size) noexcept {
  // zlib's crc32 takes a uInt length; datagrams are at most kMaxDatagramSize, far below it,
  // but feed it in chunks anyway so the function is correct for any size.
  uLong crc = ::crc32(0L, Z_NULL, 0);
  while (size > 0) {
    const uInt chunk = size > 0x40000000u ? 0x40000000u : static_cast<uInt>(size);
    crc = ::crc32(crc, data, chunk);
    data += chunk;
    size -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

bool needs_tag(const Message& m) {
  switch (m.header.type) {
    case MessageType::kHello:
    case MessageType::kChallenge:
    case MessageType::kBusy: return false;
    case MessageType::kAck: return std::get<AckMessage>(m.payload).result == AckResult::kAccepted;
    default: return true;
  }
}

namespace {
// The header and payload; the tag is what `tag_of` makes of those bytes; then the CRC.
template <typename TagOf>
Datagram encode_with(std::uint32_t sequence, double sender_time_s, const Payload& payload, TagOf tag_of) {
  Datagram d;
  Writer w(d);
  const MessageType type = type_of(payload);
  w.u32(kMagic);
  w.u16(kProtocolVersion);
  w.u16(static_cast<std::uint16_t>(type));
  w.u32(sequence);
  w.f64(sender_time_s);
  std::visit(PayloadWriter{w}, payload);
  w.bytes(d.size <= d.bytes.size() ? tag_of(d) : Tag{});
  const std::uint32_t crc = crc32_of(d.bytes.data(), std::min(d.size, d.bytes.size()));
  w.u32(crc);
  // Every message has a fixed size known at compile time; this holds by construction.
  if (d.size != datagram_size(type)) d.size = 0;
  return d;
}
}  // namespace

Datagram encode(std::uint32_t sequence, double sender_time_s, const Payload& payload,
                const SessionKey* key) {
  return encode_with(sequence, sender_time_s, payload, [key](const Datagram& d) {
    return key != nullptr ? compute_tag(*key, d.bytes.data(), d.size) : Tag{};
  });
}

Datagram encode(std::uint32_t sequence, double sender_time_s, const Payload& payload, const Tag& tag) {
  return encode_with(sequence, sender_time_s, payload, [&tag](const Datagram&) { return tag; });
}

Decoded oversized(std::size_t size) noexcept {
  Decoded d;
  d.size = size;
  d.status = DecodeStatus::kBadSize;
  return d;
}

Decoded decode(const std::uint8_t* data, std::size_t size) noexcept {
  Decoded d;
  d.size = size;
  if (data == nullptr || size < kHeaderSize + kTrailerSize || size > kMaxDatagramSize)
    return fail(d, DecodeStatus::kBadSize);

  Reader r(data, size, 0);
  if (r.u32() != kMagic) return fail(d, DecodeStatus::kBadMagic);
  d.peer_version = r.u16();
  // Checked before the CRC: a future version may protect its bytes differently, and the user
  // must read "another version", not "corrupt packets".
  if (d.peer_version != kProtocolVersion) return fail(d, DecodeStatus::kBadVersion);
  d.raw_type = r.u16();

  const std::size_t crc_at = size - kCrcSize;
  Reader crc_reader(data, size, crc_at);
  if (crc_reader.u32() != crc32_of(data, crc_at)) return fail(d, DecodeStatus::kBadCrc);
  if (!known_type(d.raw_type)) return fail(d, DecodeStatus::kUnknownType);
  const auto type = static_cast<MessageType>(d.raw_type);
  d.expected_size = datagram_size(type);
  if (size != d.expected_size) return fail(d, DecodeStatus::kBadSize);

  Header& h = d.message.header;
  h.version = d.peer_version;
  h.type = type;
  h.sequence = r.u32();
  h.sender_time_s = r.f64();
  if (!finite(h.sender_time_s)) return fail(d, DecodeStatus::kBadValue);
  for (std::size_t i = 0; i < kTagSize; ++i) d.tag[i] = data[size - kTrailerSize + i];

  switch (type) {
    case MessageType::kState: {
      StateMessage m;
      m.t_s = r.f64();
      m.pose = read_pose(r);
      m.reference = read_pose(r);
      m.reference_twist.v = r.f64();
      m.reference_twist.omega = r.f64();
      m.measured.left = r.f64();
      m.measured.right = r.f64();
      if (!finite(m.t_s) || !finite_pose(m.pose) || !finite_pose(m.reference) ||
          !finite(m.reference_twist.v) || !finite(m.reference_twist.omega) ||
          !finite(m.measured.left) || !finite(m.measured.right))
        return fail(d, DecodeStatus::kBadValue);
      d.message.payload = m;
      break;
    }
    case MessageType::kWheelCommand: {
      WheelCommandMessage m;
      m.ack_sequence = r.u32();
      const std::uint32_t kind = r.u32();
      const std::uint32_t received = r.u32();
      m.left = r.f64();
      m.right = r.f64();
      // A NaN command must never reach a motor.
      if (kind > 1 || !finite(m.left) || !finite(m.right)) return fail(d, DecodeStatus::kBadValue);
      m.kind = static_cast<CommandKind>(kind);
      m.received = received;
      d.message.payload = m;
      break;
    }
    case MessageType::kEncoder: {
      EncoderMessage m;
      m.ack_sequence = r.u32();
      m.counts_per_rev = r.u32();
      m.received = r.u32();
      m.left_counts = r.i32();
      m.right_counts = r.i32();
      m.speeds.left = r.f64();
      m.speeds.right = r.f64();
      m.odometry = read_pose(r);
      if (!finite(m.speeds.left) || !finite(m.speeds.right) || !nan_or_finite(m.odometry.x) ||
          !nan_or_finite(m.odometry.y) || !nan_or_finite(m.odometry.theta))
        return fail(d, DecodeStatus::kBadValue);
      d.message.payload = m;
      break;
    }
    case MessageType::kHeartbeat: {
      HeartbeatMessage m;
      const std::uint32_t state = r.u32();
      m.fault_flags = r.u32();
      if (state > 2) return fail(d, DecodeStatus::kBadValue);
      m.state = static_cast<ArmState>(state);
      d.message.payload = m;
      break;
    }
    case MessageType::kArm: {
      ArmMessage m;
      m.token = r.u32();
      m.watchdog_timeout_s = r.f64();
      if (!finite(m.watchdog_timeout_s)) return fail(d, DecodeStatus::kBadValue);
      d.message.payload = m;
      break;
    }
    case MessageType::kDisarm: {
      DisarmMessage m;
      m.token = r.u32();
      m.reason = r.u32();
      d.message.payload = m;
      break;
    }
    case MessageType::kAck: {
      AckMessage m;
      const std::uint32_t acked = r.u32();
      m.acked_sequence = r.u32();
      m.token = r.u32();
      const std::uint32_t result = r.u32();
      m.received = r.u32();
      if (acked > 0xFFFFu || !known_type(static_cast<std::uint16_t>(acked)) || result > 2)
        return fail(d, DecodeStatus::kBadValue);
      m.acked_type = static_cast<MessageType>(acked);
      m.result = static_cast<AckResult>(result);
      d.message.payload = m;
      break;
    }
    case MessageType::kHello: {
      HelloMessage m;
      m.token = r.u32();
      m.nonce = r.bytes<kNonceSize>();
      d.message.payload = m;
      break;
    }
    case MessageType::kChallenge: {
      ChallengeMessage m;
      m.token = r.u32();
      m.flags = r.u32();
      m.nonce = r.bytes<kNonceSize>();
      if (m.flags > kChallengeKeyRequired) return fail(d, DecodeStatus::kBadValue);
      d.message.payload = m;
      break;
    }
    case MessageType::kBusy: {
      BusyMessage m;
      m.token = r.u32();
      m.session_address = r.u32();
      m.session_port = r.u32();
      if (m.session_port > 0xFFFFu) return fail(d, DecodeStatus::kBadValue);
      d.message.payload = m;
      break;
    }
  }
  d.status = DecodeStatus::kOk;
  return d;
}

std::string describe(const Decoded& d) {
  const std::string n = std::to_string(d.size);
  switch (d.status) {
    case DecodeStatus::kOk:
      return std::string("ok: ") + to_string(d.message.header.type) + " #" +
             std::to_string(d.message.header.sequence);
    case DecodeStatus::kBadSize:
      if (d.expected_size != 0)
        return "bad size: " + n + " bytes, a " +
               to_string(static_cast<MessageType>(d.raw_type)) + " is " +
               std::to_string(d.expected_size);
      return "bad size: " + n + " bytes, a datagram is " +
             std::to_string(kHeaderSize + kTrailerSize) + " to " + std::to_string(kMaxDatagramSize);
    case DecodeStatus::kBadMagic: return "bad magic: " + n + " bytes that are not trackbench HIL";
    case DecodeStatus::kBadVersion:
      return "bad version: the peer speaks trackbench HIL protocol version " +
             std::to_string(d.peer_version) + ", this build speaks version " +
             std::to_string(kProtocolVersion) + ": refused";
    case DecodeStatus::kBadCrc: return "bad crc: " + n + "-byte datagram corrupted";
    case DecodeStatus::kUnknownType:
      return "unknown type " + std::to_string(d.raw_type) + " (" + n + " bytes)";
    case DecodeStatus::kBadValue:
      return std::string("bad value in a ") + to_string(static_cast<MessageType>(d.raw_type)) +
             ": an enum out of range or a non-finite number";
  }
  return "?";
}

}  // namespace trackbench::hil
