#include "coop/hal/can/posix/socket_carriers.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include "coop/platform/posix/udp_socket.hpp"

#include <cstring>

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the SocketCAN wire codec assumes a little-endian host");
static_assert(sizeof(struct can_frame) == coop::hal::can::kClassicWireBytes, "CAN_MTU");
static_assert(sizeof(struct canfd_frame) == coop::hal::can::kFdWireBytes, "CANFD_MTU");

namespace coop::hal::can {

namespace {

/// Wait for readability up to timeout_ns (0: poll once). kOk readable, kNotReady timeout, kWrongState error.
Status wait_readable(int fd, std::int64_t timeout_ns) {
  pollfd p{fd, POLLIN, 0};
  // poll() has millisecond resolution: use ppoll for sub-millisecond deadlines.
  timespec ts{};
  ts.tv_sec = timeout_ns / 1'000'000'000;
  ts.tv_nsec = timeout_ns % 1'000'000'000;
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int r = ppoll(&p, 1, &ts, nullptr);
    if (r > 0) return (p.revents & (POLLERR | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0 ? Status::kWrongState : Status::kOk;
    if (r == 0) return Status::kNotReady;
    if (errno != EINTR) return Status::kWrongState;
  }
  return Status::kNotReady;
}

Status send_frame(int fd, const CanFrame& frame, std::uint64_t* drops) {
  std::uint8_t buf[kFdWireBytes];
  std::size_t n = 0;
  const Status s = encode_wire(frame, buf, sizeof buf, n);
  if (!ok(s)) return s;
  for (int attempt = 0; attempt < 4; ++attempt) {
    const ssize_t w = ::send(fd, buf, n, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (w == ssize_t(n)) return Status::kOk;
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && (errno == EAGAIN || errno == ENOBUFS || errno == ECONNREFUSED)) {
      if (drops != nullptr) ++*drops;
      return Status::kOk;  // a full or absent receiver loses the frame, as a bus would: not a carrier error
    }
    return Status::kWrongState;
  }
  return Status::kWrongState;
}

Status receive_frame(int fd, CanFrame& frame, std::int64_t timeout_ns) {
  const Status w = wait_readable(fd, timeout_ns < 0 ? 0 : timeout_ns);
  if (!ok(w)) return w;
  std::uint8_t buf[kFdWireBytes + 1];
  const ssize_t r = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
  if (r < 0) {
    if (errno == EAGAIN || errno == EINTR) return Status::kNotReady;
    if (errno == ECONNREFUSED) return Status::kNotReady;  // UDP: the peer is not up (yet)
    return Status::kWrongState;
  }
  if (r == 0) return Status::kWrongState;  // peer closed (SEQPACKET)
  return decode_wire(buf, std::size_t(r), frame);
}

}  // namespace

DatagramCanCarrier::~DatagramCanCarrier() {
  if (owns_ && fd_ >= 0) ::close(fd_);
}

Status DatagramCanCarrier::send(const CanFrame& frame) noexcept { return send_frame(fd_, frame, &send_drops_); }

Status DatagramCanCarrier::receive(CanFrame& frame, std::int64_t timeout_ns) noexcept {
  return receive_frame(fd_, frame, timeout_ns);
}

Status make_socketpair(int& fd_a, int& fd_b) noexcept {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) != 0) return Status::kWrongState;
  // Room for many cycles of frames, so a slow peer loses nothing within the supervision limits.
  const int size = 1 << 20;
  for (int fd : fds) {
    (void)::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &size, sizeof size);
    (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
  }
  fd_a = fds[0];
  fd_b = fds[1];
  return Status::kOk;
}

Status open_udp_loopback(std::uint16_t local_port, std::uint16_t remote_port, int& fd_out) noexcept {
  return posix::open_loopback_udp(local_port, remote_port, 1 << 20, fd_out) == 0 ? Status::kOk : Status::kWrongState;
}

SocketCanCarrier::~SocketCanCarrier() { close(); }

void SocketCanCarrier::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Status SocketCanCarrier::open(const char* interface_name, bool fd_frames) noexcept {
  close();
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    errno_ = errno;
    return (errno_ == EAFNOSUPPORT || errno_ == EPROTONOSUPPORT || errno_ == EPERM || errno_ == EACCES)
               ? Status::kNotReady
               : Status::kWrongState;
  }
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface_name, IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
    errno_ = errno;
    ::close(fd);
    return Status::kNotReady;  // no such interface here
  }
  if (fd_frames) {
    const int on = 1;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0) {
      errno_ = errno;
      ::close(fd);
      return Status::kNotReady;
    }
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    errno_ = errno;
    ::close(fd);
    return Status::kWrongState;
  }
  fd_ = fd;
  return Status::kOk;
}

Status SocketCanCarrier::send(const CanFrame& frame) noexcept {
  if (fd_ < 0) return Status::kWrongState;
  return send_frame(fd_, frame, nullptr);
}

Status SocketCanCarrier::receive(CanFrame& frame, std::int64_t timeout_ns) noexcept {
  if (fd_ < 0) return Status::kWrongState;
  return receive_frame(fd_, frame, timeout_ns);
}

}  // namespace coop::hal::can
