#include "hil/auth.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "hil/protocol.h"

namespace trackbench::hil {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::array<std::uint8_t, 32> hmac_sha256(const std::uint8_t* key, std::size_t key_size,
                                         const std::uint8_t* data, std::size_t size) {
  std::array<std::uint8_t, 32> out{};
  unsigned int n = 0;
  // One-shot HMAC (not deprecated in OpenSSL 3); never fails for SHA-256 with these sizes.
  if (HMAC(EVP_sha256(), key, static_cast<int>(key_size), data, size, out.data(), &n) == nullptr ||
      n != out.size())
    throw std::runtime_error("hil: HMAC-SHA256 failed in libcrypto");
  return out;
}

}  // namespace

SharedKey parse_key_text(const std::string& text, const std::string& where) {
  SharedKey key;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  int first_line = 0;
  std::string digits;
  while (std::getline(in, line)) {
    ++line_no;
    std::size_t a = 0;
    while (a < line.size() && std::isspace(static_cast<unsigned char>(line[a]))) ++a;
    if (a == line.size() || line[a] == '#') continue;
    std::size_t b = line.size();
    while (b > a && std::isspace(static_cast<unsigned char>(line[b - 1]))) --b;
    if (first_line != 0)
      throw std::invalid_argument(where + ":" + std::to_string(line_no) +
                                  ": a key file holds one line of hex digits (the key was on line " +
                                  std::to_string(first_line) + ")");
    first_line = line_no;
    for (std::size_t i = a; i < b; ++i)
      if (hex_value(line[i]) < 0)
        throw std::invalid_argument(where + ":" + std::to_string(line_no) + ": expected hex digits, got '" +
                                    std::string(1, line[i]) + "' at column " + std::to_string(i + 1));
    digits = line.substr(a, b - a);
  }
  if (digits.size() % 2 != 0 || digits.size() < 2 * kMinKeySize || digits.size() > 2 * kMaxKeySize)
    throw std::invalid_argument(where + ":" + std::to_string(first_line == 0 ? 1 : first_line) +
                                ": expected " + std::to_string(2 * kMinKeySize) + " to " +
                                std::to_string(2 * kMaxKeySize) + " hex digits (an even number: a " +
                                std::to_string(kMinKeySize) + "- to " + std::to_string(kMaxKeySize) +
                                "-byte key), got " + std::to_string(digits.size()));
  for (std::size_t i = 0; i < digits.size(); i += 2)
    key.bytes.push_back(static_cast<std::uint8_t>(hex_value(digits[i]) * 16 + hex_value(digits[i + 1])));
  return key;
}

SharedKey load_key_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::is_regular_file(st))
    throw std::invalid_argument(path + ": cannot read the key file" + (ec ? ": " + ec.message() : ""));
  const fs::perms p = st.permissions();
  if ((p & (fs::perms::group_all | fs::perms::others_all)) != fs::perms::none)
    throw std::invalid_argument(path + ": the key file is readable by group or others; chmod 600 it");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open the key file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_key_text(ss.str(), path);
}

Nonce random_nonce() {
  Nonce n{};
  if (RAND_bytes(n.data(), static_cast<int>(n.size())) != 1)
    throw std::runtime_error("hil: no random source for a session nonce (OpenSSL RAND_bytes failed)");
  return n;
}

SessionKey derive_session_key(const SharedKey& key, const Nonce& testbed_nonce, const Nonce& board_nonce) {
  static constexpr char kLabel[] = "TBHL session v2";  // 15 bytes, no terminator
  std::array<std::uint8_t, sizeof kLabel - 1 + 2 * kNonceSize> input{};
  std::size_t at = 0;
  for (std::size_t i = 0; i + 1 < sizeof kLabel; ++i) input[at++] = static_cast<std::uint8_t>(kLabel[i]);
  for (auto b : testbed_nonce) input[at++] = b;
  for (auto b : board_nonce) input[at++] = b;
  SessionKey s;
  s.bytes = hmac_sha256(key.bytes.data(), key.bytes.size(), input.data(), input.size());
  return s;
}

Tag compute_tag(const SessionKey& key, const std::uint8_t* data, std::size_t size) {
  const auto full = hmac_sha256(key.bytes.data(), key.bytes.size(), data, size);
  Tag t{};
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = full[i];
  return t;
}

bool verify_datagram_tag(const SessionKey& key, const std::uint8_t* data, std::size_t size) {
  if (data == nullptr || size < kHeaderSize + kTagSize + kCrcSize) return false;
  const std::size_t tag_at = size - kCrcSize - kTagSize;
  const Tag expected = compute_tag(key, data, tag_at);
  return CRYPTO_memcmp(expected.data(), data + tag_at, kTagSize) == 0;
}

}  // namespace trackbench::hil
