// The fieldbus links against the simulated drives in lock-step on simulated time (docs/developers.md,
// "Deterministic timing"; docs/fieldbus.md, "Lock-step"). Every frame still passes the kernel's sockets
// and the production codecs, links and CiA 402 port; what changes is who waits for whom:
//
//  - SimulatedClock is the links' MonotonicClock and the port's CyclePacer: time advances only when the
//    port waits for its next cycle (to the next 1 ms boundary, like posix::PeriodicClock) or when a link
//    waits for a frame that is not coming (to its deadline, or to the moment a held-back frame is due).
//  - The master's carriers (LockstepCan, LockstepEthercat) let the simulated drives serve whatever reached
//    them before the master looks for an answer, so the drives' answers are in the master's socket when it
//    reads. The drives have no thread of their own.
//  - A frame that was sent but is not yet readable (UDP and AF_PACKET on loopback pass the kernel's
//    softirq, which a loaded machine may defer) is waited for in real time, up to a bound (default 1 s),
//    because it is known to be on its way; it never costs simulated time. A frame not there within the
//    bound is counted in lost_in_transit, which the tests assert is zero.
//
// The outcome of a run (which frames are late, lost, counted; the cycle of the safe state) is then a
// function of the scenario alone: identical run to run and independent of the machine's load.
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/config.hpp"
#include "coop/hal/can/canopen.hpp"
#include "coop/hal/cia402/cia402_port.hpp"
#include "coop/hal/ethercat/ethercat.hpp"
#include "coop/hal/robot_port.hpp"
#include "coop/tools/cia402_drive_sim.hpp"

namespace coop::tools {

/// Simulated monotonic time [ns] and a cycle pacer on it.
class SimulatedClock final : public hal::cia402::MonotonicClock, public hal::CyclePacer {
 public:
  /// period_ns: the control period the pacer keeps; start_ns: the time now.
  explicit SimulatedClock(std::int64_t period_ns = std::int64_t(config::kControlPeriod_s * 1e9 + 0.5),
                          std::int64_t start_ns = 0) noexcept
      : now_(start_ns), next_deadline_(start_ns + period_ns), period_(period_ns) {}

  [[nodiscard]] std::int64_t now_ns() noexcept override { return now_; }
  /// Time moves to t if t is later; it never goes back.
  void advance_to(std::int64_t t_ns) noexcept {
    if (t_ns > now_) now_ = t_ns;
  }
  /// To the next deadline on the grid start + k period. A cycle that overran whole periods skips their
  /// deadlines and counts them (as posix::PeriodicClock does). With a real-time pacer attached, that one
  /// is waited for as well (the run then also keeps wall time; its outcome is the same).
  void wait_next_cycle() noexcept override;

  /// Pace in wall time too (e.g. coop-sim --realtime); nullptr: as fast as the computation allows.
  void set_real_time_pacer(hal::CyclePacer* pacer) noexcept { real_time_ = pacer; }
  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycles_; }
  [[nodiscard]] std::uint64_t overruns() const noexcept { return overruns_; }
  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_; }

 private:
  std::int64_t now_;
  std::int64_t next_deadline_;
  std::int64_t period_;
  std::uint64_t cycles_ = 0;
  std::uint64_t overruns_ = 0;
  hal::CyclePacer* real_time_ = nullptr;
};

struct LockstepStats {
  std::uint64_t to_drives = 0;       ///< frames the master sent
  std::uint64_t from_drives = 0;     ///< frames the drives sent
  std::uint64_t lost_in_transit = 0; ///< sent, but not readable within the real-time transit bound
  std::uint64_t simulated_waits = 0; ///< master receives that ran into their (simulated) deadline
};

/// Real-time bound on one frame's way through the loopback [ns].
inline constexpr std::int64_t kDefaultTransitBound_ns = 1'000'000'000;

/// CANopen: one master carrier and one drive carrier per bus (any CanCarrier: socketpair, UDP), the
/// simulated drives served in lock-step. Use master(b) for the CanopenLink and drive(b) for CanDriveSim,
/// then attach() the CanDriveSim. The link's clock and the port's pacer must be `clock`.
class LockstepCan {
 public:
  LockstepCan(hal::can::CanCarrier* const* master_inner, hal::can::CanCarrier* const* drive_inner, std::size_t buses,
              SimulatedClock& clock) noexcept;
  LockstepCan(const LockstepCan&) = delete;
  LockstepCan& operator=(const LockstepCan&) = delete;

  void attach(CanDriveSim& drives) noexcept { drives_ = &drives; }
  /// The carriers for CanopenLink (masters) and CanDriveSim (drives), `buses` of each.
  [[nodiscard]] hal::can::CanCarrier* const* masters() noexcept { return master_ptr_; }
  [[nodiscard]] hal::can::CanCarrier* const* drives() noexcept { return drive_ptr_; }
  [[nodiscard]] const LockstepStats& stats() const noexcept { return stats_; }
  void set_transit_bound_ns(std::int64_t bound_ns) noexcept { transit_bound_ns_ = bound_ns; }

 private:
  /// One end of a bus: the master's (receives in lock-step) or the drives' (never waits).
  class End final : public hal::can::CanCarrier {
   public:
    Status send(const hal::can::CanFrame& frame) noexcept override { return owner->send(*this, frame); }
    Status receive(hal::can::CanFrame& frame, std::int64_t timeout_ns) noexcept override {
      return owner->receive(*this, frame, timeout_ns);
    }
    int native_handle() const noexcept override { return inner->native_handle(); }
    LockstepCan* owner = nullptr;
    hal::can::CanCarrier* inner = nullptr;
    std::size_t bus = 0;
    bool master = false;
  };
  Status send(End& end, const hal::can::CanFrame& frame) noexcept;
  Status receive(End& end, hal::can::CanFrame& frame, std::int64_t timeout_ns) noexcept;
  /// A frame from `inner`, waiting in real time (bounded) while `in_flight` says one is on its way.
  Status take(hal::can::CanCarrier& inner, std::uint64_t& in_flight, hal::can::CanFrame& frame) noexcept;

  End master_[hal::can::kMaxBuses];
  End drive_[hal::can::kMaxBuses];
  hal::can::CanCarrier* master_ptr_[hal::can::kMaxBuses] = {};
  hal::can::CanCarrier* drive_ptr_[hal::can::kMaxBuses] = {};
  std::uint64_t to_drives_in_flight_[hal::can::kMaxBuses] = {};
  std::uint64_t to_master_in_flight_[hal::can::kMaxBuses] = {};
  SimulatedClock& clock_;
  CanDriveSim* drives_ = nullptr;
  std::int64_t transit_bound_ns_ = kDefaultTransitBound_ns;
  LockstepStats stats_{};
};

/// EtherCAT-style: the master's and the drives' carrier (UDP pair or AF_PACKET on lo), the simulated
/// slaves served in lock-step. Use master() for the EthercatLink and drive() for EthercatDriveSim, then
/// attach() the EthercatDriveSim. The link's clock and the port's pacer must be `clock`.
class LockstepEthercat {
 public:
  LockstepEthercat(hal::ethercat::EthercatCarrier& master_inner, hal::ethercat::EthercatCarrier& drive_inner,
                   SimulatedClock& clock) noexcept;
  LockstepEthercat(const LockstepEthercat&) = delete;
  LockstepEthercat& operator=(const LockstepEthercat&) = delete;

  void attach(EthercatDriveSim& drives) noexcept { drives_ = &drives; }
  [[nodiscard]] hal::ethercat::EthercatCarrier& master() noexcept { return master_; }
  [[nodiscard]] hal::ethercat::EthercatCarrier& drive() noexcept { return drive_; }
  [[nodiscard]] const LockstepStats& stats() const noexcept { return stats_; }
  void set_transit_bound_ns(std::int64_t bound_ns) noexcept { transit_bound_ns_ = bound_ns; }

 private:
  /// The master's end (receives in lock-step) or the slaves' (never waits).
  class End final : public hal::ethercat::EthercatCarrier {
   public:
    Status send(const std::uint8_t* bytes, std::size_t size) noexcept override { return owner->send(*this, bytes, size); }
    Status receive(std::uint8_t* bytes, std::size_t capacity, std::size_t& size, std::int64_t timeout_ns) noexcept override {
      return owner->receive(*this, bytes, capacity, size, timeout_ns);
    }
    bool with_ethernet() const noexcept override { return inner->with_ethernet(); }
    int native_handle() const noexcept override { return inner->native_handle(); }
    LockstepEthercat* owner = nullptr;
    hal::ethercat::EthercatCarrier* inner = nullptr;
    bool master = false;
  };
  Status send(End& end, const std::uint8_t* bytes, std::size_t size) noexcept;
  Status receive(End& end, std::uint8_t* bytes, std::size_t capacity, std::size_t& size, std::int64_t timeout_ns) noexcept;
  Status take(hal::ethercat::EthercatCarrier& inner, std::uint64_t& in_flight, std::uint8_t* bytes, std::size_t capacity,
              std::size_t& size) noexcept;

  End master_;
  End drive_;
  std::uint64_t to_drives_in_flight_ = 0;
  std::uint64_t to_master_in_flight_ = 0;
  SimulatedClock& clock_;
  EthercatDriveSim* drives_ = nullptr;
  std::int64_t transit_bound_ns_ = kDefaultTransitBound_ns;
  LockstepStats stats_{};
};

}  // namespace coop::tools
