// The HIL decoder (hil/protocol.h): decode never crashes or reads past the datagram, and whatever
// it accepts re-encodes to exactly the bytes it was given (the same properties as
// tests/hil/decoder_random_test.cpp). Each input is tried as is and with its last 4 bytes
// replaced by the right CRC, so the fuzzer reaches the payload checks instead of stopping at the
// CRC every time.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "hil/protocol.h"

namespace {
void check(const std::uint8_t* data, std::size_t size) {
  using namespace trackbench::hil;
  const Decoded d = decode(data, size);
  (void)describe(d);
  if (d.ok()) {
    const Datagram again = encode(d.message.header.sequence, d.message.header.sender_time_s,
                                  d.message.payload, d.tag);
    if (again.size != size || std::memcmp(again.data(), data, size) != 0) {
      std::fprintf(stderr, "fuzz: an accepted datagram of %zu bytes does not re-encode to itself\n", size);
      std::abort();
    }
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check(data, size);
  if (size >= trackbench::hil::kCrcSize && size <= 4096) {
    std::vector<std::uint8_t> fixed(data, data + size);
    const std::uint32_t crc = trackbench::hil::crc32_of(fixed.data(), size - 4);
    for (std::size_t i = 0; i < 4; ++i)
      fixed[size - 4 + i] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
    check(fixed.data(), fixed.size());
  }
  return 0;
}
