// Session authentication for the HIL protocol (docs/hil-protocol.md, "Sessions and keys"): a
// shared key read from a file, nonces, the session key both sides derive from them, and the
// HMAC-SHA256 tag (truncated to 16 bytes) every session datagram carries. The MAC is OpenSSL's
// (libcrypto); nothing here touches a socket.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace trackbench::hil {

inline constexpr std::size_t kNonceSize = 16;
inline constexpr std::size_t kTagSize = 16;     // HMAC-SHA256, first 16 of its 32 bytes
inline constexpr std::size_t kMinKeySize = 16;  // bytes; 32 recommended
inline constexpr std::size_t kMaxKeySize = 64;  // one SHA-256 block: longer keys would be hashed

using Nonce = std::array<std::uint8_t, kNonceSize>;
using Tag = std::array<std::uint8_t, kTagSize>;

// The long-term secret shared by a testbed and the board it was configured for.
struct SharedKey {
  std::vector<std::uint8_t> bytes;
};

// The key of one session, HMAC-SHA256(shared key, "TBHL session v2" || testbed nonce || board
// nonce): a datagram tagged in one session is worthless in any other.
struct SessionKey {
  std::array<std::uint8_t, 32> bytes{};
};

// Reads a key file: hex digits (32 to 128 of them, a 16- to 64-byte key), blank lines and lines
// starting with '#' ignored, whitespace around the digits ignored. The file must not be
// readable by group or others (like an ssh key). Throws std::invalid_argument naming the file
// and line: "/path/board.key:2: expected hex digits, got 'x'".
SharedKey load_key_file(const std::string& path);
// The same from text already read (`where` names it in errors).
SharedKey parse_key_text(const std::string& text, const std::string& where);

// 16 bytes from the operating system's random source (OpenSSL RAND_bytes). Throws
// std::runtime_error if it has none.
Nonce random_nonce();

SessionKey derive_session_key(const SharedKey& key, const Nonce& testbed_nonce, const Nonce& board_nonce);

// HMAC-SHA256(session key, data[0 .. size-1]), truncated to 16 bytes.
Tag compute_tag(const SessionKey& key, const std::uint8_t* data, std::size_t size);
// Checks the tag of a whole datagram (header, payload, tag, CRC): the tag sits in the 16 bytes
// before the CRC and covers everything before it. Constant time in the tag's bytes.
bool verify_datagram_tag(const SessionKey& key, const std::uint8_t* data, std::size_t size);

}  // namespace trackbench::hil
