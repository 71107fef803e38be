// A UDP socket with one owner (RAII), IPv4 only. The only place in trackbench that touches the
// BSD socket API: this header declares project types only; the socket headers stay in the .cpp.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace trackbench::hil {

// An IPv4 address and UDP port, both in host byte order.
struct Endpoint {
  std::uint32_t address = 0x7F000001u;  // 127.0.0.1
  std::uint16_t port = 0;               // 0 when binding: let the kernel choose
  bool operator==(const Endpoint& o) const { return address == o.address && port == o.port; }
  bool operator!=(const Endpoint& o) const { return !(*this == o); }
};

// "127.0.0.1" or "localhost" (dotted-quad IPv4 only, no name lookup: a HIL link names its peer
// exactly). Port must be in 0..65535. Empty result if either is malformed.
std::optional<Endpoint> parse_endpoint(const std::string& address, long long port);
std::string to_string(const Endpoint& e);  // "127.0.0.1:47810"
bool is_any_address(const Endpoint& e);    // 0.0.0.0: every interface

class UdpSocket {
 public:
  using Clock = std::chrono::steady_clock;

  // Binds a non-blocking socket. Binding 0.0.0.0 (every interface) happens only when the caller
  // passes it: the scenario default is 127.0.0.1. Throws std::runtime_error naming the endpoint
  // and the system's reason ("hil: cannot bind 127.0.0.1:47810: Address already in use").
  explicit UdpSocket(const Endpoint& bind_to);
  ~UdpSocket();
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  // The bound address and port (the kernel's choice when bound to port 0).
  Endpoint local_endpoint() const;

  // Connects the socket to `peer`: from then on the kernel delivers only datagrams whose source
  // is exactly that address and port; anything another process sends to this port is dropped
  // before it is queued, so it can neither be misread nor crowd the peer's datagrams out of the
  // bounded receive queue. What was queued before (since the bind) is discarded. Throws
  // std::runtime_error naming the peer if the kernel refuses.
  void connect_to(const Endpoint& peer);

  // Sends one datagram. Returns false on a transient failure (ENOBUFS, EAGAIN, a full queue):
  // UDP gives no delivery guarantee anyway, so the caller counts it and goes on.
  bool send_to(const Endpoint& to, const std::uint8_t* data, std::size_t size);

  enum class Status { kDatagram, kTimeout, kError };
  struct Received {
    Status status = Status::kTimeout;
    std::size_t size = 0;           // bytes copied into the buffer
    std::size_t datagram_size = 0;  // the datagram's real size; > size: it was truncated
    Endpoint from;
  };
  // Waits until one datagram arrives or `deadline` passes (a deadline in the past: just looks).
  // Copies at most `capacity` bytes; a longer datagram is truncated and reported as such.
  Received receive_until(std::uint8_t* buffer, std::size_t capacity, Clock::time_point deadline);

 private:
  int fd_ = -1;
};

}  // namespace trackbench::hil
