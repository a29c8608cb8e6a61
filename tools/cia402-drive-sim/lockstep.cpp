// The fieldbus links against the simulated drives in lock-step on simulated time (lockstep.hpp).
#include "coop/tools/lockstep.hpp"

namespace coop::tools {

using namespace coop::hal;

namespace {

/// One datagram through `receive(timeout_ns)`. While `in_flight` says one is on its way through the kernel,
/// it is waited for in real time (up to bound_ns), never on simulated time; one not there by then is
/// counted lost in transit. A datagram taken (frame or malformed) leaves the in-flight count.
template <class Receive>
Status take_datagram(Receive&& receive, std::uint64_t& in_flight, std::int64_t bound_ns, LockstepStats& stats) noexcept {
  Status s = receive(std::int64_t(0));
  if (s == Status::kNotReady && in_flight > 0) {
    const std::int64_t start = monotonic_ns();
    for (std::int64_t left = bound_ns; s == Status::kNotReady && left > 0; left = bound_ns - (monotonic_ns() - start))
      s = receive(left);
    if (s == Status::kNotReady) {
      stats.lost_in_transit += in_flight;
      in_flight = 0;
    }
  }
  if (s != Status::kNotReady && s != Status::kWrongState && in_flight > 0) --in_flight;
  return s;
}

/// The master's receive in lock-step: take what is there; else let the drives serve what reached them
/// (`serve`), and take their answer; else move simulated time to the next held-back frame (`next_due`)
/// or to the deadline. Bounded: each round returns, serves, or moves time (to at most the 64 frames the
/// drives can hold back, then the deadline).
template <class Take, class Serve, class NextDue>
Status lockstep_receive(Take&& take, Serve&& serve, NextDue&& next_due, const std::uint64_t& to_master_in_flight,
                        SimulatedClock& clock, std::int64_t timeout_ns, LockstepStats& stats) noexcept {
  const std::int64_t end = clock.now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  for (int round = 0; round < 4096; ++round) {
    const Status s = take();
    if (s != Status::kNotReady) return s;
    const Status served = serve();
    if (!ok(served)) return served;
    if (to_master_in_flight > 0) continue;  // the drives answered on this carrier
    // Nothing is on its way to this carrier: the wait runs to the next held-back frame or to the deadline.
    const std::int64_t due = next_due();
    if (due >= 0 && due <= end) {
      clock.advance_to(due);
      continue;
    }
    if (timeout_ns > 0) ++stats.simulated_waits;
    clock.advance_to(end);
    return Status::kNotReady;
  }
  return Status::kNotReady;
}

}  // namespace

// ---- SimulatedClock ----------------------------------------------------------------------------------------

void SimulatedClock::wait_next_cycle() noexcept {
  if (real_time_ != nullptr) real_time_->wait_next_cycle();
  ++cycles_;
  if (now_ < next_deadline_) now_ = next_deadline_;
  next_deadline_ += period_;
  // The cycle overran whole periods (a link waited into its deadline): those deadlines are gone.
  while (next_deadline_ <= now_) {
    ++overruns_;
    next_deadline_ += period_;
  }
}

// ---- LockstepCan ---------------------------------------------------------------------------------------------

LockstepCan::LockstepCan(can::CanCarrier* const* master_inner, can::CanCarrier* const* drive_inner, std::size_t buses,
                         SimulatedClock& clock) noexcept
    : clock_(clock) {
  for (std::size_t b = 0; b < buses && b < can::kMaxBuses; ++b) {
    master_[b].owner = this;
    master_[b].inner = master_inner[b];
    master_[b].bus = b;
    master_[b].master = true;
    drive_[b].owner = this;
    drive_[b].inner = drive_inner[b];
    drive_[b].bus = b;
    master_ptr_[b] = &master_[b];
    drive_ptr_[b] = &drive_[b];
  }
}

Status LockstepCan::take(can::CanCarrier& inner, std::uint64_t& in_flight, can::CanFrame& frame) noexcept {
  return take_datagram([&](std::int64_t timeout_ns) { return inner.receive(frame, timeout_ns); }, in_flight,
                       transit_bound_ns_, stats_);
}

Status LockstepCan::send(End& end, const can::CanFrame& frame) noexcept {
  const Status s = end.inner->send(frame);
  if (ok(s)) {
    ++(end.master ? to_drives_in_flight_[end.bus] : to_master_in_flight_[end.bus]);
    ++(end.master ? stats_.to_drives : stats_.from_drives);
  }
  return s;
}

Status LockstepCan::receive(End& end, can::CanFrame& frame, std::int64_t timeout_ns) noexcept {
  const std::size_t b = end.bus;
  if (!end.master) return take(*end.inner, to_drives_in_flight_[b], frame);  // the drives never wait
  return lockstep_receive([&] { return take(*end.inner, to_master_in_flight_[b], frame); },
                          [&] { return drives_ != nullptr ? drives_->poll(0) : Status::kOk; },
                          [&] { return drives_ != nullptr ? drives_->next_due_ns() : std::int64_t(-1); },
                          to_master_in_flight_[b], clock_, timeout_ns, stats_);
}

// ---- LockstepEthercat ------------------------------------------------------------------------------------------

LockstepEthercat::LockstepEthercat(ethercat::EthercatCarrier& master_inner, ethercat::EthercatCarrier& drive_inner,
                                   SimulatedClock& clock) noexcept
    : clock_(clock) {
  master_.owner = this;
  master_.inner = &master_inner;
  master_.master = true;
  drive_.owner = this;
  drive_.inner = &drive_inner;
}

Status LockstepEthercat::take(ethercat::EthercatCarrier& inner, std::uint64_t& in_flight, std::uint8_t* bytes,
                              std::size_t capacity, std::size_t& size) noexcept {
  return take_datagram([&](std::int64_t timeout_ns) { return inner.receive(bytes, capacity, size, timeout_ns); },
                       in_flight, transit_bound_ns_, stats_);
}

Status LockstepEthercat::send(End& end, const std::uint8_t* bytes, std::size_t size) noexcept {
  const Status s = end.inner->send(bytes, size);
  if (ok(s)) {
    ++(end.master ? to_drives_in_flight_ : to_master_in_flight_);
    ++(end.master ? stats_.to_drives : stats_.from_drives);
  }
  return s;
}

Status LockstepEthercat::receive(End& end, std::uint8_t* bytes, std::size_t capacity, std::size_t& size,
                                 std::int64_t timeout_ns) noexcept {
  if (!end.master) return take(*end.inner, to_drives_in_flight_, bytes, capacity, size);  // never waits
  auto serve = [&] {
    // The slaves take one frame per poll: serve all that reached them, then release what is due.
    if (drives_ == nullptr) return Status::kOk;
    Status served = Status::kOk;
    do {
      served = drives_->poll(0);
    } while (ok(served) && to_drives_in_flight_ > 0);
    return served;
  };
  return lockstep_receive([&] { return take(*end.inner, to_master_in_flight_, bytes, capacity, size); }, serve,
                          [&] { return drives_ != nullptr ? drives_->next_due_ns() : std::int64_t(-1); },
                          to_master_in_flight_, clock_, timeout_ns, stats_);
}

}  // namespace coop::tools
