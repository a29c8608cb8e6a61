// Host carriers for the EtherCAT-style exchange (POSIX): UDP (port 34980, the EtherCAT-over-UDP payload) on
// the loopback, and raw Ethernet frames (AF_PACKET, EtherType 0x88A4) where permitted (root or CAP_NET_RAW).
#pragma once

#include <cstdint>

#include "coop/hal/ethercat/ethercat.hpp"

namespace coop::hal::ethercat {

/// A UDP socket (connected, e.g. from can::open_udp_loopback or open_udp below) or any datagram fd.
class DatagramEthercatCarrier final : public EthercatCarrier {
 public:
  explicit DatagramEthercatCarrier(int fd, bool owns_fd = true) noexcept : fd_(fd), owns_(owns_fd) {}
  ~DatagramEthercatCarrier();
  DatagramEthercatCarrier(const DatagramEthercatCarrier&) = delete;
  DatagramEthercatCarrier& operator=(const DatagramEthercatCarrier&) = delete;
  [[nodiscard]] Status send(const std::uint8_t* bytes, std::size_t size) noexcept override;
  [[nodiscard]] Status receive(std::uint8_t* bytes, std::size_t capacity, std::size_t& size,
                               std::int64_t timeout_ns) noexcept override;
  [[nodiscard]] bool with_ethernet() const noexcept override { return false; }
  [[nodiscard]] int native_handle() const noexcept override { return fd_; }

 private:
  int fd_ = -1;
  bool owns_ = false;
};

/// UDP on 127.0.0.1: bound to local_port, connected to remote_port (0: not connected).
[[nodiscard]] Status open_udp(std::uint16_t local_port, std::uint16_t remote_port, int& fd) noexcept;

/// Raw Ethernet frames on an interface (AF_PACKET, SOCK_RAW, EtherType 0x88A4). Only frames whose source
/// MAC is `peer` are received (on the loopback every socket also sees its own frames).
class RawEthercatCarrier final : public EthercatCarrier {
 public:
  RawEthercatCarrier() noexcept = default;
  ~RawEthercatCarrier();
  RawEthercatCarrier(const RawEthercatCarrier&) = delete;
  RawEthercatCarrier& operator=(const RawEthercatCarrier&) = delete;
  /// kNotReady when raw sockets are not permitted (EPERM without CAP_NET_RAW) or the interface is missing.
  [[nodiscard]] Status open(const char* interface_name, const Mac& peer) noexcept;
  [[nodiscard]] Status send(const std::uint8_t* bytes, std::size_t size) noexcept override;
  [[nodiscard]] Status receive(std::uint8_t* bytes, std::size_t capacity, std::size_t& size,
                               std::int64_t timeout_ns) noexcept override;
  [[nodiscard]] bool with_ethernet() const noexcept override { return true; }
  [[nodiscard]] int native_handle() const noexcept override { return fd_; }

 private:
  int fd_ = -1;
  int ifindex_ = 0;
  Mac peer_{};
};

}  // namespace coop::hal::ethercat
