// The fieldbus links against the simulated drives in lock-step on simulated time (lockstep.hpp).
#include "coop/tools/lockstep.hpp"

namespace coop::tools {

using namespace coop::hal;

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
  Status s = inner.receive(frame, 0);
  if (s == Status::kNotReady && in_flight > 0) {
    // Known to be on its way through the kernel: wait for it in real time, never on simulated time.
    const std::int64_t start = monotonic_ns();
    for (std::int64_t left = transit_bound_ns_; s == Status::kNotReady && left > 0;
         left = transit_bound_ns_ - (monotonic_ns() - start))
      s = inner.receive(frame, left);
    if (s == Status::kNotReady) {
      stats_.lost_in_transit += in_flight;
      in_flight = 0;
    }
  }
  if (s != Status::kNotReady && s != Status::kWrongState && in_flight > 0) --in_flight;  // a datagram was taken
  return s;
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
  const std::int64_t end = o.clock_.now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  // Bounded: each round either returns, or serves the drives, or moves simulated time to a held-back
  // frame's due time (at most the 64 the drives can hold), or to the deadline.
  for (int round = 0; round < 4096; ++round) {
    const Status s = o.take(*inner, o.to_master_in_flight_[bus], frame);
    if (s != Status::kNotReady) return s;
    if (o.drives_ != nullptr) {
      const Status served = o.drives_->poll(0);
      if (!ok(served)) return served;
    }
    if (o.to_master_in_flight_[bus] > 0) continue;  // the drives answered on this bus
    // Nothing is on its way to this bus: the wait runs to the next held-back frame or to the deadline.
    const std::int64_t due = o.drives_ != nullptr ? o.drives_->next_due_ns() : -1;
    if (due >= 0 && due <= end) {
      o.clock_.advance_to(due);
      continue;
    }
    if (timeout_ns > 0) ++o.stats_.simulated_waits;
    o.clock_.advance_to(end);
    return Status::kNotReady;
  }
  return Status::kNotReady;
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
  Status s = inner.receive(bytes, capacity, size, 0);
  if (s == Status::kNotReady && in_flight > 0) {
    const std::int64_t start = monotonic_ns();
    for (std::int64_t left = transit_bound_ns_; s == Status::kNotReady && left > 0;
         left = transit_bound_ns_ - (monotonic_ns() - start))
      s = inner.receive(bytes, capacity, size, left);
    if (s == Status::kNotReady) {
      stats_.lost_in_transit += in_flight;
      in_flight = 0;
    }
  }
  if (s != Status::kNotReady && s != Status::kWrongState && in_flight > 0) --in_flight;
  return s;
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
  const std::int64_t end = o.clock_.now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  for (int round = 0; round < 4096; ++round) {
    const Status s = o.take(*inner, o.to_master_in_flight_, bytes, capacity, size);
    if (s != Status::kNotReady) return s;
    if (o.drives_ != nullptr) {
      // The slaves take one frame per poll: serve all that reached them, then release what is due.
      do {
        const Status served = o.drives_->poll(0);
        if (!ok(served)) return served;
      } while (o.to_drives_in_flight_ > 0);
    }
    if (o.to_master_in_flight_ > 0) continue;
    const std::int64_t due = o.drives_ != nullptr ? o.drives_->next_due_ns() : -1;
    if (due >= 0 && due <= end) {
      o.clock_.advance_to(due);
      continue;
    }
    if (timeout_ns > 0) ++o.stats_.simulated_waits;
    o.clock_.advance_to(end);
    return Status::kNotReady;
  }
  return Status::kNotReady;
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
