// FRI over real UDP sockets on loopback, stepped on simulated time (coop-sim --transport fri, docs/fri.md
// "Stepped over UDP"): the remote's FriUdpTransport and the emulated KRC's KrcUdpDriver exchange every
// datagram through the kernel's sockets exactly as in the paced set-up, but the KRC ticks when the remote
// waits past the next cycle boundary (as LockstepTransport does in memory), so a run is deterministic,
// independent of the machine's load and as fast as the computation allows. The remote never waits for a
// datagram on simulated time: a datagram sent but not yet received is waited for in real time (bounded),
// then counted as lost in transit. With a pacer the KRC ticks at its cycle in wall time instead.
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/hal/fri/posix/fri_udp_transport.hpp"
#include "krc_emulator.hpp"
#include "krc_udp.hpp"

namespace coop::fri_sim {

struct SteppedUdpStats {
  std::uint64_t krc_ticks = 0;
  std::uint64_t measurements_sent = 0, measurements_received = 0;
  std::uint64_t commands_sent = 0, commands_received = 0;
  std::uint64_t lost_in_transit = 0;  ///< sent, but not there within the real-time bound
};

class SteppedUdpTransport final : public hal::fri::FriTransport {
 public:
  /// `remote`: the remote side's open sockets; `driver`: the KRC side's, sending to `remote`'s ports.
  SteppedUdpTransport(KrcEmulator& krc, KrcUdpDriver& driver, hal::fri::FriUdpTransport& remote) noexcept;

  [[nodiscard]] Status receive(std::size_t arm, std::uint8_t* buffer, std::size_t capacity,
                               std::size_t& size) noexcept override;
  [[nodiscard]] Status send(std::size_t arm, const std::uint8_t* data, std::size_t size) noexcept override;
  void wait_until(std::uint64_t deadline_ns) noexcept override;
  [[nodiscard]] std::uint64_t now_ns() noexcept override { return time_ns_; }

  /// The status of the KRC's last tick (a plant failure shows here).
  [[nodiscard]] Status last_tick_status() const noexcept { return last_tick_status_; }
  [[nodiscard]] const SteppedUdpStats& stats() const noexcept { return stats_; }
  /// Pace the KRC's ticks in real time (e.g. hal::PeriodicPacer at its cycle); nullptr: as fast as possible.
  void set_pacer(hal::CyclePacer* pacer) noexcept { pacer_ = pacer; }
  /// Real-time bound on one datagram's way through loopback [ns] (default 1 s).
  void set_transit_bound_ns(std::uint64_t bound_ns) noexcept { transit_bound_ns_ = bound_ns; }

 private:
  void take_commands(double now_s) noexcept;

  KrcEmulator& krc_;
  KrcUdpDriver& driver_;
  hal::fri::FriUdpTransport& remote_;
  std::uint64_t period_ns_;
  std::uint64_t time_ns_ = 0;
  std::uint64_t next_tick_ns_ = 0;
  std::uint64_t in_flight_measurements_ = 0;  // sent by the KRC, not yet taken by the remote
  std::uint64_t in_flight_commands_ = 0;      // sent by the remote, not yet taken by the KRC
  std::uint64_t transit_bound_ns_ = 1'000'000'000;
  hal::CyclePacer* pacer_ = nullptr;
  Status last_tick_status_ = Status::kOk;
  SteppedUdpStats stats_{};
};

}  // namespace coop::fri_sim
