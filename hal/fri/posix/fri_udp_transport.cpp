// POSIX UDP transport of the FRI robot port (fri_udp_transport.hpp).
#include "coop/hal/fri/posix/fri_udp_transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace coop::hal::fri {

std::uint64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::uint64_t(ts.tv_sec) * 1000000000ull + std::uint64_t(ts.tv_nsec);
}

FriUdpTransport::~FriUdpTransport() { close(); }

void FriUdpTransport::close() noexcept {
  for (std::size_t i = 0; i < kArms; ++i) {
    if (fd_[i] >= 0) ::close(fd_[i]);
    fd_[i] = -1;
    bound_port_[i] = 0;
    peer_known_[i] = peer_fixed_[i] = false;
  }
}

Status FriUdpTransport::open(const FriUdpConfig& config) noexcept {
  close();
  for (std::size_t i = 0; i < kArms; ++i) {
    const FriUdpArmConfig& c = config.arm[i];
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_port = htons(c.local_port);
    if (c.local_address == nullptr || inet_pton(AF_INET, c.local_address, &local.sin_addr) != 1) {
      close();
      return Status::kInvalidArgument;
    }
    if (c.peer_address != nullptr) {
      in_addr peer{};
      if (inet_pton(AF_INET, c.peer_address, &peer) != 1) {
        close();
        return Status::kInvalidArgument;
      }
      peer_ip_[i] = peer.s_addr;
      peer_port_[i] = htons(c.peer_port);
      peer_fixed_[i] = true;
      peer_known_[i] = c.peer_port != 0;
    }
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) {
      close();
      return Status::kWrongState;
    }
    fd_[i] = fd;
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
      close();
      return Status::kWrongState;
    }
    sockaddr_in bound{};
    socklen_t len = sizeof bound;
    if (::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len) != 0) {
      close();
      return Status::kWrongState;
    }
    bound_port_[i] = ntohs(bound.sin_port);
  }
  return Status::kOk;
}

Status FriUdpTransport::receive(std::size_t arm, std::uint8_t* buffer, std::size_t capacity,
                                std::size_t& size) noexcept {
  size = 0;
  if (arm >= kArms || fd_[arm] < 0) return Status::kWrongState;
  for (int attempt = 0; attempt < 64; ++attempt) {  // bounded: skip foreign datagrams
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd_[arm], buffer, capacity, MSG_DONTWAIT | MSG_TRUNC,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) return Status::kNotReady;  // EAGAIN (or an error: nothing to take)
    if (peer_fixed_[arm] && (from.sin_addr.s_addr != peer_ip_[arm] ||
                             (peer_port_[arm] != 0 && from.sin_port != peer_port_[arm]))) {
      ++foreign_[arm];
      continue;
    }
    if (!peer_fixed_[arm] || peer_port_[arm] == 0) {
      peer_ip_[arm] = from.sin_addr.s_addr;
      peer_port_[arm] = from.sin_port;
      peer_known_[arm] = true;
    }
    size = std::size_t(n);
    return Status::kOk;
  }
  return Status::kNotReady;
}

Status FriUdpTransport::send(std::size_t arm, const std::uint8_t* data, std::size_t size) noexcept {
  if (arm >= kArms || fd_[arm] < 0 || !peer_known_[arm]) return Status::kWrongState;
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = peer_ip_[arm];
  to.sin_port = peer_port_[arm];
  const ssize_t n = ::sendto(fd_[arm], data, size, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  return n == ssize_t(size) ? Status::kOk : Status::kBusy;
}

void FriUdpTransport::wait_until(std::uint64_t deadline_ns) noexcept {
  const std::uint64_t now = monotonic_ns();
  if (now >= deadline_ns) return;
  const std::uint64_t wait = deadline_ns - now;
  pollfd fds[kArms];
  nfds_t n = 0;
  for (std::size_t i = 0; i < kArms; ++i)
    if (fd_[i] >= 0) fds[n++] = pollfd{fd_[i], POLLIN, 0};
  timespec ts{};
  ts.tv_sec = time_t(wait / 1000000000ull);
  ts.tv_nsec = long(wait % 1000000000ull);
  (void)::ppoll(fds, n, &ts, nullptr);
}

std::uint64_t FriUdpTransport::now_ns() noexcept { return monotonic_ns(); }

}  // namespace coop::hal::fri
