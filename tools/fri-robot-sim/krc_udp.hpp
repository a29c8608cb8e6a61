// Real-time UDP driver of the emulated KRC (krc_emulator.hpp): every cycle_s on an absolute-deadline
// clock it ticks the emulator and sends the due measurements to each arm's remote; between ticks it
// waits on both sockets and hands every arriving command to the emulator with its arrival time.
// Loopback only in this project's tests (127.0.0.1). Bounded: runs a given number of cycles.
#pragma once

#include <atomic>
#include <cstdint>

#include "krc_emulator.hpp"

namespace coop::fri_sim {

struct KrcUdpConfig {
  const char* remote_address = "127.0.0.1";   ///< FRIHOST
  std::uint16_t remote_port[2] = {hal::fri::kDefaultRemotePort, hal::fri::kDefaultRemotePort + 1};  ///< FRISOCK
  const char* local_address = "127.0.0.1";
  std::uint16_t local_port[2] = {0, 0};        ///< 0: any free port
};

struct KrcUdpStats {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;       ///< cycles started later than half a cycle after their deadline
  std::uint64_t send_errors = 0;
  double max_tick_lateness_s = 0.0;
};

/// Give the calling thread SCHED_FIFO at `priority` (1..99) and lock the process's memory, as FRI
/// remotes and the KRC run. True when granted (root or CAP_SYS_NICE); false leaves it as it was.
bool request_realtime(int priority) noexcept;
/// Back to SCHED_OTHER for the calling thread.
void release_realtime() noexcept;

class KrcUdpDriver {
 public:
  KrcUdpDriver() = default;
  ~KrcUdpDriver();
  KrcUdpDriver(const KrcUdpDriver&) = delete;
  KrcUdpDriver& operator=(const KrcUdpDriver&) = delete;

  [[nodiscard]] Status open(const KrcUdpConfig& config) noexcept;
  void close() noexcept;
  /// Run up to `cycles` cycles (or until *stop becomes true), paced at the emulator's cycle.
  [[nodiscard]] Status run(KrcEmulator& krc, std::uint64_t cycles, const std::atomic<bool>* stop) noexcept;
  /// One step's pieces, for drivers that give the emulator their own time (stepped_udp_transport.hpp):
  /// wait up to timeout_ns (real time) for a command datagram, then hand every arrived one to the
  /// emulator with time now_s. Returns how many were taken.
  std::size_t take_commands(KrcEmulator& krc, double now_s, std::uint64_t timeout_ns) noexcept;
  /// Send every datagram the emulator has due; sent[arm] counts the ones sent per arm.
  void send_due(KrcEmulator& krc, std::size_t sent[2]) noexcept;
  [[nodiscard]] const KrcUdpStats& stats() const noexcept { return stats_; }
  [[nodiscard]] std::uint16_t local_port(std::size_t arm) const noexcept { return bound_[arm]; }

 private:
  int fd_[2] = {-1, -1};
  std::uint16_t bound_[2] = {0, 0};
  std::uint32_t remote_ip_ = 0;      // network order
  std::uint16_t remote_port_[2] = {0, 0};
  KrcUdpStats stats_{};
};

}  // namespace coop::fri_sim
