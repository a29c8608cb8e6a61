#include "coop/hal/ethercat/posix/socket_carriers.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include "coop/platform/posix/udp_socket.hpp"

#include <cstring>
#include <ctime>

namespace coop::hal::ethercat {

namespace {

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

Status wait_readable(int fd, std::int64_t timeout_ns) {
  pollfd p{fd, POLLIN, 0};
  timespec ts{};
  if (timeout_ns < 0) timeout_ns = 0;
  ts.tv_sec = timeout_ns / 1'000'000'000;
  ts.tv_nsec = timeout_ns % 1'000'000'000;
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int r = ppoll(&p, 1, &ts, nullptr);
    if (r > 0) return Status::kOk;
    if (r == 0) return Status::kNotReady;
    if (errno != EINTR) return Status::kWrongState;
  }
  return Status::kNotReady;
}

}  // namespace

DatagramEthercatCarrier::~DatagramEthercatCarrier() {
  if (owns_ && fd_ >= 0) ::close(fd_);
}

Status DatagramEthercatCarrier::send(const std::uint8_t* bytes, std::size_t size) noexcept {
  const ssize_t w = ::send(fd_, bytes, size, MSG_NOSIGNAL | MSG_DONTWAIT);
  if (w == ssize_t(size)) return Status::kOk;
  if (w < 0 && (errno == EAGAIN || errno == ENOBUFS || errno == ECONNREFUSED || errno == EINTR)) return Status::kOk;  // lost
  return Status::kWrongState;
}

Status DatagramEthercatCarrier::receive(std::uint8_t* bytes, std::size_t capacity, std::size_t& size,
                                        std::int64_t timeout_ns) noexcept {
  for (int attempt = 0; attempt < 4; ++attempt) {
    const Status w = wait_readable(fd_, timeout_ns);
    if (!ok(w)) return w;
    const ssize_t r = ::recv(fd_, bytes, capacity, MSG_DONTWAIT);
    if (r >= 0) {
      size = std::size_t(r);
      return Status::kOk;
    }
    if (errno == ECONNREFUSED || errno == EAGAIN || errno == EINTR) {
      timeout_ns = 0;
      continue;
    }
    return Status::kWrongState;
  }
  return Status::kNotReady;
}

Status open_udp(std::uint16_t local_port, std::uint16_t remote_port, int& fd_out) noexcept {
  return posix::open_loopback_udp(local_port, remote_port, 0, fd_out) == 0 ? Status::kOk : Status::kWrongState;
}

RawEthercatCarrier::~RawEthercatCarrier() {
  if (fd_ >= 0) ::close(fd_);
}

Status RawEthercatCarrier::open(const char* interface_name, const Mac& peer) noexcept {
  const int fd = ::socket(AF_PACKET, SOCK_RAW | SOCK_CLOEXEC, htons(kEtherType));
  if (fd < 0) return (errno == EPERM || errno == EACCES || errno == EAFNOSUPPORT) ? Status::kNotReady : Status::kWrongState;
  const unsigned index = if_nametoindex(interface_name);
  if (index == 0) {
    ::close(fd);
    return Status::kNotReady;
  }
  sockaddr_ll a{};
  a.sll_family = AF_PACKET;
  a.sll_protocol = htons(kEtherType);
  a.sll_ifindex = int(index);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return Status::kNotReady;
  }
  fd_ = fd;
  ifindex_ = int(index);
  peer_ = peer;
  return Status::kOk;
}

Status RawEthercatCarrier::send(const std::uint8_t* bytes, std::size_t size) noexcept {
  if (fd_ < 0) return Status::kWrongState;
  const ssize_t w = ::send(fd_, bytes, size, MSG_DONTWAIT);
  if (w == ssize_t(size)) return Status::kOk;
  if (w < 0 && (errno == EAGAIN || errno == ENOBUFS || errno == EINTR)) return Status::kOk;  // lost
  return Status::kWrongState;
}

Status RawEthercatCarrier::receive(std::uint8_t* bytes, std::size_t capacity, std::size_t& size,
                                   std::int64_t timeout_ns) noexcept {
  if (fd_ < 0) return Status::kWrongState;
  const std::int64_t deadline = now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  for (int k = 0; k < 256; ++k) {
    const std::int64_t left = deadline - now_ns();
    const Status w = wait_readable(fd_, left > 0 ? left : 0);
    if (!ok(w)) return w;
    sockaddr_ll from{};
    socklen_t len = sizeof from;
    const ssize_t r = ::recvfrom(fd_, bytes, capacity, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
    if (r < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      return Status::kWrongState;
    }
    // Skip our own transmissions and frames of other stations.
    if (from.sll_pkttype == PACKET_OUTGOING || r < 12 || std::memcmp(bytes + 6, peer_.b, 6) != 0) {
      continue;  // the caller's deadline still holds
    }
    size = std::size_t(r);
    return Status::kOk;
  }
  return Status::kNotReady;
}

}  // namespace coop::hal::ethercat
