#include "hil/udp_socket.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace trackbench::hil {

namespace {

sockaddr_in to_sockaddr(const Endpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(e.port);
  a.sin_addr.s_addr = htonl(e.address);
  return a;
}

Endpoint from_sockaddr(const sockaddr_in& a) {
  Endpoint e;
  e.address = ntohl(a.sin_addr.s_addr);
  e.port = ntohs(a.sin_port);
  return e;
}

[[noreturn]] void fail(const std::string& what, const Endpoint& e) {
  throw std::runtime_error("hil: " + what + " " + to_string(e) + ": " + std::strerror(errno));
}

}  // namespace

std::optional<Endpoint> parse_endpoint(const std::string& address, long long port) {
  if (port < 0 || port > 65535) return std::nullopt;
  const std::string a = address == "localhost" ? "127.0.0.1" : address;
  std::uint32_t value = 0;
  int parts = 0;
  std::size_t i = 0;
  while (parts < 4) {
    // One decimal component of 1 to 3 digits, 0..255.
    std::size_t digits = 0;
    std::uint32_t component = 0;
    while (i < a.size() && a[i] >= '0' && a[i] <= '9' && digits < 4) {
      component = component * 10 + static_cast<std::uint32_t>(a[i] - '0');
      ++i;
      ++digits;
    }
    if (digits == 0 || digits > 3 || component > 255) return std::nullopt;
    value = (value << 8) | component;
    ++parts;
    if (parts < 4) {
      if (i >= a.size() || a[i] != '.') return std::nullopt;
      ++i;
    }
  }
  if (i != a.size()) return std::nullopt;
  Endpoint e;
  e.address = value;
  e.port = static_cast<std::uint16_t>(port);
  return e;
}

std::string to_string(const Endpoint& e) {
  return std::to_string(e.address >> 24) + "." + std::to_string((e.address >> 16) & 0xFF) + "." +
         std::to_string((e.address >> 8) & 0xFF) + "." + std::to_string(e.address & 0xFF) + ":" +
         std::to_string(e.port);
}

bool is_any_address(const Endpoint& e) { return e.address == 0; }

UdpSocket::UdpSocket(const Endpoint& bind_to) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail("cannot create a UDP socket for", bind_to);
  // A bounded kernel queue: at 100 datagrams/s of at most 112 bytes, 64 KiB holds seconds of
  // traffic; anything older than that is useless to a 10 ms loop anyway.
  const int rcvbuf = 64 * 1024;
  (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  const sockaddr_in a = to_sockaddr(bind_to);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int saved = errno;
    ::close(fd_);
    fd_ = -1;
    errno = saved;
    fail("cannot bind", bind_to);
  }
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

Endpoint UdpSocket::local_endpoint() const {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0) return Endpoint{0, 0};
  return from_sockaddr(a);
}

void UdpSocket::connect_to(const Endpoint& peer) {
  const sockaddr_in a = to_sockaddr(peer);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) fail("cannot connect to", peer);
  // connect() filters only what arrives after it: datagrams queued since bind() may be anyone's
  // (a local flood during the arm handshake got 6 of them read). Discard them, so that only the
  // peer is ever read; the board sends nothing before it is armed, so nothing of its is lost.
  // Bounded by the queue, which no one else can refill now.
  std::uint8_t scratch[1];
  for (int i = 0; i < 1000000 && ::recv(fd_, scratch, sizeof scratch, MSG_DONTWAIT | MSG_TRUNC) >= 0; ++i) {
  }
}

bool UdpSocket::send_to(const Endpoint& to, const std::uint8_t* data, std::size_t size) {
  const sockaddr_in a = to_sockaddr(to);
  for (int attempt = 0; attempt < 2; ++attempt) {  // one retry, only for EINTR
    const ssize_t n =
        ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    if (n == static_cast<ssize_t>(size)) return true;
    if (n < 0 && errno == EINTR) continue;
    return false;
  }
  return false;
}

UdpSocket::Received UdpSocket::receive_until(std::uint8_t* buffer, std::size_t capacity,
                                             Clock::time_point deadline) {
  Received r;
  // Bounded: each pass either returns or waits until the deadline; EINTR restarts the wait
  // with the remaining time, so the loop ends at the deadline at the latest.
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    // MSG_TRUNC makes Linux return the datagram's real length even when it did not fit.
    const ssize_t n = ::recvfrom(fd_, buffer, capacity, MSG_TRUNC | MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (n >= 0) {
      r.status = Status::kDatagram;
      r.datagram_size = static_cast<std::size_t>(n);
      r.size = r.datagram_size < capacity ? r.datagram_size : capacity;
      r.from = from_sockaddr(from);
      return r;
    }
    // A connected socket reports an ICMP "port unreachable" for an earlier send (the board not
    // listening yet) once, as ECONNREFUSED: the error is cleared by reporting it, so waiting on
    // cannot spin.
    const bool icmp_noise = errno == ECONNREFUSED;
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR && !icmp_noise) {
      // Other errors: report, never spin.
      r.status = Status::kError;
      return r;
    }
    const auto now = Clock::now();
    if (now >= deadline) {
      r.status = Status::kTimeout;
      return r;
    }
    const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now);
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(wait.count() / 1000000000LL);
    ts.tv_nsec = static_cast<long>(wait.count() % 1000000000LL);
    pollfd p{fd_, POLLIN, 0};
    // ppoll rather than poll: poll's millisecond timeout would round a 10 ms loop's waits badly.
    const int ready = ::ppoll(&p, 1, &ts, nullptr);
    if (ready < 0 && errno != EINTR) {
      r.status = Status::kError;
      return r;
    }
  }
}

}  // namespace trackbench::hil
