// Host carriers for CANopen (POSIX): the real SocketCAN raw socket (PF_CAN, CAN_RAW, CAN FD per socket when
// asked) and a datagram channel (a socketpair or a UDP socket on the loopback) that carries the same
// SocketCAN wire frames, for tests and for the simulated drives on machines without the vcan module.
#pragma once

#include <cstdint>

#include "coop/hal/can/canopen.hpp"

namespace coop::hal::can {

/// Any connected datagram file descriptor (AF_UNIX SOCK_SEQPACKET/SOCK_DGRAM pair, connected UDP socket).
/// One SocketCAN wire frame (16 or 72 bytes) per datagram.
class DatagramCanCarrier final : public CanCarrier {
 public:
  DatagramCanCarrier() noexcept = default;
  explicit DatagramCanCarrier(int fd, bool owns_fd = true) noexcept : fd_(fd), owns_(owns_fd) {}
  ~DatagramCanCarrier();
  DatagramCanCarrier(const DatagramCanCarrier&) = delete;
  DatagramCanCarrier& operator=(const DatagramCanCarrier&) = delete;

  [[nodiscard]] Status send(const CanFrame& frame) noexcept override;
  [[nodiscard]] Status receive(CanFrame& frame, std::int64_t timeout_ns) noexcept override;
  [[nodiscard]] int fd() const noexcept { return fd_; }
  [[nodiscard]] int native_handle() const noexcept override { return fd_; }
  /// Frames lost by the carrier itself (a full socket buffer on send).
  [[nodiscard]] std::uint64_t send_drops() const noexcept { return send_drops_; }

 private:
  int fd_ = -1;
  bool owns_ = false;
  std::uint64_t send_drops_ = 0;
};

/// Two connected ends of an AF_UNIX SOCK_SEQPACKET pair (message boundaries kept, in order, reliable).
/// kWrongState if the system refuses.
[[nodiscard]] Status make_socketpair(int& fd_a, int& fd_b) noexcept;
/// A UDP socket bound to 127.0.0.1:local_port and connected to 127.0.0.1:remote_port (0: bind only).
[[nodiscard]] Status open_udp_loopback(std::uint16_t local_port, std::uint16_t remote_port, int& fd) noexcept;

/// The SocketCAN raw socket on a CAN interface (e.g. "can0", "vcan0").
class SocketCanCarrier final : public CanCarrier {
 public:
  SocketCanCarrier() noexcept = default;
  ~SocketCanCarrier();
  SocketCanCarrier(const SocketCanCarrier&) = delete;
  SocketCanCarrier& operator=(const SocketCanCarrier&) = delete;

  /// Open and bind. kNotReady when PF_CAN or the interface is not available on this machine (no module,
  /// no such interface): callers (and tests) skip then. kWrongState for other errors. fd_frames: enable
  /// CAN_RAW_FD_FRAMES (the interface must have an FD MTU).
  [[nodiscard]] Status open(const char* interface_name, bool fd_frames) noexcept;
  void close() noexcept;
  [[nodiscard]] Status send(const CanFrame& frame) noexcept override;
  [[nodiscard]] Status receive(CanFrame& frame, std::int64_t timeout_ns) noexcept override;
  [[nodiscard]] int last_errno() const noexcept { return errno_; }
  [[nodiscard]] int native_handle() const noexcept override { return fd_; }

 private:
  int fd_ = -1;
  int errno_ = 0;
};

}  // namespace coop::hal::can
