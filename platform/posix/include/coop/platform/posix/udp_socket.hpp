// A UDP socket on the loopback interface, bound to a local port and optionally connected to a remote one:
// the carrier the fieldbus transports' tests and simulated drives use (docs/fieldbus.md).
#pragma once

#include <cstdint>

namespace coop::posix {

/// Opens an AF_INET datagram socket (close-on-exec, SO_REUSEADDR) bound to 127.0.0.1:local_port and, when
/// remote_port != 0, connected to 127.0.0.1:remote_port. receive_buffer_bytes > 0 sets SO_RCVBUF.
/// 0, or the errno of the call that failed to create, bind or connect the socket (fd_out unchanged).
[[nodiscard]] int open_loopback_udp(std::uint16_t local_port, std::uint16_t remote_port, int receive_buffer_bytes,
                                       int& fd_out) noexcept;

}  // namespace coop::posix
