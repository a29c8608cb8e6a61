// FRI over real UDP sockets, stepped on simulated time (stepped_udp_transport.hpp).
#include "stepped_udp_transport.hpp"

namespace coop::fri_sim {

SteppedUdpTransport::SteppedUdpTransport(KrcEmulator& krc, KrcUdpDriver& driver,
                                         hal::fri::FriUdpTransport& remote) noexcept
    : krc_(krc), driver_(driver), remote_(remote), period_ns_(std::uint64_t(krc.config().cycle_s * 1e9 + 0.5)) {}

Status SteppedUdpTransport::receive(std::size_t arm, std::uint8_t* buffer, std::size_t capacity,
                                    std::size_t& size) noexcept {
  const Status s = remote_.receive(arm, buffer, capacity, size);
  if (ok(s)) {
    ++stats_.measurements_received;
    if (in_flight_measurements_ > 0) --in_flight_measurements_;
  }
  return s;
}

Status SteppedUdpTransport::send(std::size_t arm, const std::uint8_t* data, std::size_t size) noexcept {
  const Status s = remote_.send(arm, data, size);
  if (!ok(s)) return s;
  ++stats_.commands_sent;
  ++in_flight_commands_;
  // The KRC takes the answer when it arrives: at this simulated time (its latency is the remote's compute
  // time on simulated time, i.e. none), waiting for it in real time (bounded).
  take_commands(double(time_ns_) * 1e-9);
  return s;
}

void SteppedUdpTransport::take_commands(double now_s) noexcept {
  const std::uint64_t start = hal::fri::monotonic_ns();
  while (in_flight_commands_ > 0) {
    const std::size_t taken = driver_.take_commands(krc_, now_s, 1'000'000);
    stats_.commands_received += taken;
    in_flight_commands_ -= taken < in_flight_commands_ ? taken : in_flight_commands_;
    if (in_flight_commands_ > 0 && hal::fri::monotonic_ns() - start >= transit_bound_ns_) {
      stats_.lost_in_transit += in_flight_commands_;
      in_flight_commands_ = 0;
    }
  }
}

void SteppedUdpTransport::wait_until(std::uint64_t deadline_ns) noexcept {
  if (in_flight_measurements_ > 0) {
    // A measurement is on its way through the kernel: wait for it in real time, not on simulated time.
    const std::uint64_t start = hal::fri::monotonic_ns();
    remote_.wait_until(start + transit_bound_ns_);
    if (hal::fri::monotonic_ns() - start >= transit_bound_ns_) {
      stats_.lost_in_transit += in_flight_measurements_;
      in_flight_measurements_ = 0;
    }
    return;
  }
  if (next_tick_ns_ > deadline_ns) {
    if (deadline_ns > time_ns_) time_ns_ = deadline_ns;
    return;
  }
  if (next_tick_ns_ > time_ns_) time_ns_ = next_tick_ns_;
  const double now_s = double(time_ns_) * 1e-9;
  take_commands(now_s);  // anything still on its way belongs to the cycle the KRC closes now
  if (pacer_ != nullptr) pacer_->wait_next_cycle();
  last_tick_status_ = krc_.tick(now_s);
  ++stats_.krc_ticks;
  next_tick_ns_ += period_ns_;
  std::size_t sent[2] = {0, 0};
  driver_.send_due(krc_, sent);
  stats_.measurements_sent += sent[0] + sent[1];
  in_flight_measurements_ += sent[0] + sent[1];
}

}  // namespace coop::fri_sim
