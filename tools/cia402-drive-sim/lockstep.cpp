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
    : buses_(buses < can::kMaxBuses ? buses : can::kMaxBuses), clock_(clock) {
  for (std::size_t b = 0; b < buses_; ++b) {
    master_[b].owner = this;
    master_[b].inner = master_inner[b];
    master_[b].bus = b;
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

Status LockstepCan::MasterSide::send(const can::CanFrame& frame) noexcept {
  const Status s = inner->send(frame);
  if (ok(s)) {
    ++owner->to_drives_in_flight_[bus];
    ++owner->stats_.to_drives;
  }
  return s;
}

Status LockstepCan::MasterSide::receive(can::CanFrame& frame, std::int64_t timeout_ns) noexcept {
  LockstepCan& o = *owner;
  return lockstep_receive([&] { return o.take(*inner, o.to_master_in_flight_[bus], frame); },
                          [&] { return o.drives_ != nullptr ? o.drives_->poll(0) : Status::kOk; },
                          [&] { return o.drives_ != nullptr ? o.drives_->next_due_ns() : std::int64_t(-1); },
                          o.to_master_in_flight_[bus], o.clock_, timeout_ns, o.stats_);
}

Status LockstepCan::DriveSide::send(const can::CanFrame& frame) noexcept {
  const Status s = inner->send(frame);
  if (ok(s)) {
    ++owner->to_master_in_flight_[bus];
    ++owner->stats_.from_drives;
  }
  return s;
}

Status LockstepCan::DriveSide::receive(can::CanFrame& frame, std::int64_t) noexcept {
  // The drives never wait in lock-step: they are served when the master waits.
  return owner->take(*inner, owner->to_drives_in_flight_[bus], frame);
}

// ---- LockstepEthercat ------------------------------------------------------------------------------------------

LockstepEthercat::LockstepEthercat(ethercat::EthercatCarrier& master_inner, ethercat::EthercatCarrier& drive_inner,
                                   SimulatedClock& clock) noexcept
    : clock_(clock) {
  master_.owner = this;
  master_.inner = &master_inner;
  drive_.owner = this;
  drive_.inner = &drive_inner;
}

Status LockstepEthercat::take(ethercat::EthercatCarrier& inner, std::uint64_t& in_flight, std::uint8_t* bytes,
                              std::size_t capacity, std::size_t& size) noexcept {
  return take_datagram([&](std::int64_t timeout_ns) { return inner.receive(bytes, capacity, size, timeout_ns); },
                       in_flight, transit_bound_ns_, stats_);
}

Status LockstepEthercat::MasterSide::send(const std::uint8_t* bytes, std::size_t size) noexcept {
  const Status s = inner->send(bytes, size);
  if (ok(s)) {
    ++owner->to_drives_in_flight_;
    ++owner->stats_.to_drives;
  }
  return s;
}

Status LockstepEthercat::MasterSide::receive(std::uint8_t* bytes, std::size_t capacity, std::size_t& size,
                                             std::int64_t timeout_ns) noexcept {
  LockstepEthercat& o = *owner;
  auto serve = [&] {
    // The slaves take one frame per poll: serve all that reached them, then release what is due.
    if (o.drives_ == nullptr) return Status::kOk;
    Status served = Status::kOk;
    do {
      served = o.drives_->poll(0);
    } while (ok(served) && o.to_drives_in_flight_ > 0);
    return served;
  };
  return lockstep_receive([&] { return o.take(*inner, o.to_master_in_flight_, bytes, capacity, size); }, serve,
                          [&] { return o.drives_ != nullptr ? o.drives_->next_due_ns() : std::int64_t(-1); },
                          o.to_master_in_flight_, o.clock_, timeout_ns, o.stats_);
}

Status LockstepEthercat::DriveSide::send(const std::uint8_t* bytes, std::size_t size) noexcept {
  const Status s = inner->send(bytes, size);
  if (ok(s)) {
    ++owner->to_master_in_flight_;
    ++owner->stats_.from_drives;
  }
  return s;
}

Status LockstepEthercat::DriveSide::receive(std::uint8_t* bytes, std::size_t capacity, std::size_t& size,
                                            std::int64_t) noexcept {
  return owner->take(*inner, owner->to_drives_in_flight_, bytes, capacity, size);
}

}  // namespace coop::tools
