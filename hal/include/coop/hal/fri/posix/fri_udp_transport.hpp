// POSIX UDP transport of the FRI robot port: one UDP socket per arm (docs/fri.md, "Transport").
// Each socket is bound to the local port its KRC sends to (dlrrc.ini FRISOCK; default 49938 for arm 1,
// 49939 for arm 2 on one host) and answers to the address the last valid-looking datagram came from,
// unless a peer is configured, in which case only that peer's datagrams are taken (others are dropped and
// counted). Host only (sockets); the port logic stays portable (fri_robot_port.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/hal/fri/fri_robot_port.hpp"

namespace coop::hal::fri {

struct FriUdpArmConfig {
  const char* local_address = "0.0.0.0";  ///< interface to bind ("127.0.0.1" for loopback tests)
  std::uint16_t local_port = kDefaultRemotePort;  ///< 0: any free port (see FriUdpTransport::local_port)
  const char* peer_address = nullptr;     ///< the KRC; nullptr: answer whoever sent the measurement
  std::uint16_t peer_port = 0;            ///< with peer_address: the KRC's port (0: any)
};

struct FriUdpConfig {
  FriUdpArmConfig arm[kArms] = {FriUdpArmConfig{}, FriUdpArmConfig{"0.0.0.0", kDefaultRemotePort + 1, nullptr, 0}};
};

class FriUdpTransport final : public FriTransport {
 public:
  FriUdpTransport() = default;
  ~FriUdpTransport();
  FriUdpTransport(const FriUdpTransport&) = delete;
  FriUdpTransport& operator=(const FriUdpTransport&) = delete;

  /// Open and bind both sockets. kInvalidArgument for a bad address, kWrongState if a socket cannot be
  /// created or bound (port in use).
  [[nodiscard]] Status open(const FriUdpConfig& config) noexcept;
  void close() noexcept;

  [[nodiscard]] Status receive(std::size_t arm, std::uint8_t* buffer, std::size_t capacity,
                               std::size_t& size) noexcept override;
  [[nodiscard]] Status send(std::size_t arm, const std::uint8_t* data, std::size_t size) noexcept override;
  void wait_until(std::uint64_t deadline_ns) noexcept override;
  [[nodiscard]] std::uint64_t now_ns() noexcept override;

  /// The bound local port of an arm's socket (after open; useful with local_port 0).
  [[nodiscard]] std::uint16_t local_port(std::size_t arm) const noexcept { return bound_port_[arm]; }
  /// Datagrams dropped because they came from another address than the configured peer.
  [[nodiscard]] std::uint64_t foreign_datagrams(std::size_t arm) const noexcept { return foreign_[arm]; }

 private:
  int fd_[kArms] = {-1, -1};
  std::uint16_t bound_port_[kArms] = {0, 0};
  std::uint64_t foreign_[kArms] = {0, 0};
  // peer addresses (sockaddr_in kept as raw fields to keep system headers out of this header)
  std::uint32_t peer_ip_[kArms] = {0, 0};     // network order
  std::uint16_t peer_port_[kArms] = {0, 0};   // network order
  bool peer_fixed_[kArms] = {false, false};
  bool peer_known_[kArms] = {false, false};
};

/// Monotonic clock [ns] (CLOCK_MONOTONIC).
[[nodiscard]] std::uint64_t monotonic_ns() noexcept;

}  // namespace coop::hal::fri
