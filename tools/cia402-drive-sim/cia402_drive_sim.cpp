#include "coop/tools/cia402_drive_sim.hpp"

#include "coop/platform/posix/periodic_clock.hpp"

#include <poll.h>
#include <time.h>

#include <cmath>
#include <cstdlib>

namespace coop::tools {

using namespace coop::hal;
using cia402::DriveState;

std::int64_t monotonic_ns() noexcept { return posix::monotonic_ns(); }

// ---- SimDrives -------------------------------------------------------------------------------------------

SimDrives::SimDrives(sim::Plant& plant, const cia402::JointScaling* scaling, const FaultPlan& faults,
                     cia402::MonotonicClock* clock) noexcept
    : plant_(plant), clock_(clock), faults_(faults) {
  for (std::size_t i = 0; i < kDrives; ++i) scaling_[i] = scaling[i];
}

std::int64_t SimDrives::now_ns() noexcept { return clock_ != nullptr ? clock_->now_ns() : monotonic_ns(); }

void SimDrives::power_on() noexcept {
  for (std::size_t i = 0; i < kDrives; ++i) {
    dev_[i].power_on();
    target_[i] = applied_[i] = 0;
  }
  cycles_ = 0;
  all_enabled_before_ = false;
}

void SimDrives::apply_outputs(std::size_t i, const cia402::RxPdo& out) noexcept {
  (void)dev_[i].apply(out.controlword);
  dev_[i].set_mode(out.mode);
  target_[i] = out.target_torque;
  const int a = std::abs(int(out.target_torque));
  if (a > max_abs_target_[i]) max_abs_target_[i] = a;
  if (std::fabs(cia402::torque_Nm(scaling_[i], out.target_torque)) > scaling_[i].torque_limit_Nm + 1e-9) ++limit_violations_;
}

std::int64_t SimDrives::cycle() noexcept {
  bool all_enabled = true;
  for (const auto& d : dev_)
    if (!d.torque_enabled()) all_enabled = false;
  if (all_enabled && all_enabled_before_) {
    Vec14 tau;
    for (std::size_t i = 0; i < kDrives; ++i) {
      std::int16_t pm = 0;
      // The drive limits to its maximum torque itself (0x6072 = the joint's limit).
      (void)cia402::torque_permille(scaling_[i], cia402::torque_Nm(scaling_[i], target_[i]), pm);
      applied_[i] = pm;
      tau(Eigen::Index(i)) = cia402::torque_Nm(scaling_[i], pm);
    }
    if (hook_ != nullptr) hook_(hook_user_, plant_, plant_steps_);
    if (ok(plant_.step(tau))) ++plant_steps_;
  } else {
    for (auto& a : applied_) a = 0;  // brakes hold, no motor torque
  }
  new_fault_ = kDrives;
  for (std::size_t i = 0; i < kDrives; ++i) (void)dev_[i].step();
  if (faults_.drive_fault_cycle >= 0 && cycles_ == faults_.drive_fault_cycle && faults_.drive_fault_drive < kDrives) {
    dev_[faults_.drive_fault_drive].raise_fault(faults_.drive_fault_code);
    new_fault_ = faults_.drive_fault_drive;
  }
  bool enabled_now = true;
  for (const auto& d : dev_)
    if (!d.torque_enabled()) enabled_now = false;
  all_enabled_before_ = enabled_now;
  return cycles_++;
}

cia402::TxPdo SimDrives::inputs(std::size_t i) const noexcept {
  cia402::TxPdo in;
  const sim::PlantState& s = plant_.state();
  in.statusword = dev_[i].statusword();
  in.mode_display = dev_[i].mode_display();
  (void)cia402::position_increments(scaling_[i], s.q(Eigen::Index(i)), in.position);
  (void)cia402::velocity_increments(scaling_[i], s.qd(Eigen::Index(i)), in.velocity);
  in.torque = applied_[i];
  return in;
}

// ---- CanDriveSim -----------------------------------------------------------------------------------------

CanDriveSim::CanDriveSim(SimDrives& drives, can::CanCarrier* const* buses, const CanSimConfig& config) noexcept
    : drives_(drives), config_(config) {
  for (std::size_t b = 0; b < config.buses && b < can::kMaxBuses; ++b) buses_[b] = buses[b];
}

void CanDriveSim::power_on() noexcept {
  drives_.power_on();
  for (std::size_t i = 0; i < kDrives; ++i) {
    operational_[i] = false;
    const std::size_t b = i / config_.drives_per_bus;
    send(b, can::make_heartbeat(std::uint8_t(config_.first_node + i % config_.drives_per_bus), can::nmt::kBootUp), false);
  }
}

void CanDriveSim::send(std::size_t bus, const can::CanFrame& f, bool late) noexcept {
  if (late) {
    if (late_count_ < sizeof late_ / sizeof late_[0])
      late_[late_count_++] = Late{drives_.now_ns() + drives_.faults().late_delay_ns, bus, f};
    return;
  }
  (void)buses_[bus]->send(f);
}

void CanDriveSim::flush_late(bool all) noexcept {
  const std::int64_t now = drives_.now_ns();
  std::size_t kept = 0;
  for (std::size_t k = 0; k < late_count_; ++k) {
    if (all || late_[k].due_ns <= now) (void)buses_[late_[k].bus]->send(late_[k].frame);
    else late_[kept++] = late_[k];
  }
  late_count_ = kept;
}

void CanDriveSim::serve(std::size_t bus, const can::CanFrame& f) noexcept {
  can::Message m;
  if (!ok(can::decode_message(f, config_.fd, m))) return;
  switch (m.kind) {
    case can::MessageKind::kNmt:
      for (std::size_t j = 0; j < config_.drives_per_bus; ++j) {
        const std::size_t i = bus * config_.drives_per_bus + j;
        const std::uint8_t node = std::uint8_t(config_.first_node + j);
        if (m.nmt_target != 0 && m.nmt_target != node) continue;
        if (m.nmt_command == can::nmt::kStart) operational_[i] = true;
        if (m.nmt_command == can::nmt::kStop || m.nmt_command == can::nmt::kEnterPreOperational) operational_[i] = false;
      }
      return;
    case can::MessageKind::kSync:
      sync_pending_[bus] = true;
      sync_counter_ = m.sync_counter;
      return;
    case can::MessageKind::kRpdo1: {
      if (m.node < config_.first_node) return;
      const std::size_t j = std::size_t(m.node - config_.first_node);
      if (j >= config_.drives_per_bus) return;
      const std::size_t i = bus * config_.drives_per_bus + j;
      if (operational_[i]) drives_.apply_outputs(i, m.rpdo);
      return;
    }
    default: return;
  }
}

void CanDriveSim::respond(std::size_t bus) noexcept {
  const std::int64_t c = drives_.cycles() - 1;  // the cycle just completed
  const FaultPlan& fp = drives_.faults();
  const bool lost = FaultPlan::in(fp.lost_from, fp.lost_count, c);
  const bool late = FaultPlan::in(fp.late_from, fp.late_count, c);
  for (std::size_t j = 0; j < config_.drives_per_bus; ++j) {
    const std::size_t i = bus * config_.drives_per_bus + j;
    const std::uint8_t node = std::uint8_t(config_.first_node + j);
    if (drives_.new_fault() == i)
      send(bus, can::make_emcy(node, drives_.device(i).error_code(), 0x01), false);
    if (operational_[i] && !lost) {
      can::CanFrame frames[2];
      const std::size_t n = can::make_tpdos(node, drives_.inputs(i), sync_counter_, config_.fd, config_.brs, frames);
      for (std::size_t k = 0; k < n; ++k) send(bus, frames[k], late);
    }
    if (config_.heartbeat_period_cycles > 0 && c % std::int64_t(config_.heartbeat_period_cycles) == 0)
      send(bus, can::make_heartbeat(node, operational_[i] ? can::nmt::kOperational : can::nmt::kPreOperational), false);
  }
}

Status CanDriveSim::poll(std::int64_t timeout_ns) noexcept {
  pollfd fds[can::kMaxBuses];
  for (std::size_t b = 0; b < config_.buses; ++b) fds[b] = pollfd{buses_[b]->native_handle(), POLLIN, 0};
  if (late_count_ > 0) {
    const std::int64_t wait = late_[0].due_ns - drives_.now_ns();
    if (wait < timeout_ns) timeout_ns = wait > 0 ? wait : 0;
  }
  timespec ts{timeout_ns / 1'000'000'000, timeout_ns % 1'000'000'000};
  (void)ppoll(fds, nfds_t(config_.buses), &ts, nullptr);
  flush_late(false);
  // Drain everything queued on all buses first: the RPDOs of every bus precede the next SYNC.
  for (int round = 0; round < 2; ++round) {
    for (std::size_t b = 0; b < config_.buses; ++b) {
      can::CanFrame f;
      for (int k = 0; k < 1024; ++k) {
        const Status s = buses_[b]->receive(f, 0);
        if (s == Status::kNotReady) break;
        if (s == Status::kWrongState) return s;
        if (!ok(s)) continue;
        ++frames_in_;
        serve(b, f);
      }
    }
  }
  bool any = false;
  for (std::size_t b = 0; b < config_.buses; ++b) any = any || sync_pending_[b];
  if (!any) return Status::kOk;
  if (sync_counter_ != stepped_counter_) {
    (void)drives_.cycle();
    stepped_counter_ = sync_counter_;
  }
  for (std::size_t b = 0; b < config_.buses; ++b) {
    if (!sync_pending_[b]) continue;
    sync_pending_[b] = false;
    respond(b);
  }
  return Status::kOk;
}

// ---- EthercatDriveSim ------------------------------------------------------------------------------------

Status EthercatDriveSim::poll(std::int64_t timeout_ns) noexcept {
  if (held_due_ns_ >= 0) {
    const std::int64_t wait = held_due_ns_ - drives_.now_ns();
    if (wait < timeout_ns) timeout_ns = wait > 0 ? wait : 0;
  }
  std::uint8_t buf[hal::ethercat::kEthernetFrameBytes + 64];
  std::size_t n = 0;
  const Status r = carrier_.receive(buf, sizeof buf, n, timeout_ns);
  if (held_due_ns_ >= 0 && drives_.now_ns() >= held_due_ns_) {
    (void)carrier_.send(held_, held_size_);
    held_due_ns_ = -1;
  }
  if (r == Status::kNotReady) return Status::kOk;
  if (!ok(r)) return r;
  const bool eth = carrier_.with_ethernet();
  hal::ethercat::Frame f;
  if (!ok(hal::ethercat::decode_frame(buf, n, eth, f))) return Status::kOk;  // not ours
  ++frames_in_;
  for (std::size_t i = 0; i < kDrives; ++i) drives_.apply_outputs(i, f.out[i]);
  const std::int64_t c = drives_.cycle();
  for (std::size_t i = 0; i < kDrives; ++i) f.in[i] = drives_.inputs(i);
  const FaultPlan& fp = drives_.faults();
  f.wkc = hal::ethercat::kExpectedWkc;
  if (FaultPlan::in(fp.wrong_wkc_from, fp.wrong_wkc_count, c)) f.wkc = std::uint16_t(f.wkc - 1);
  if (FaultPlan::in(fp.lost_from, fp.lost_count, c)) return Status::kOk;
  f.destination = f.source;
  f.source = mac;
  std::uint8_t out[hal::ethercat::kEthernetFrameBytes];
  std::size_t m = 0;
  if (!ok(hal::ethercat::encode_frame(f, eth, out, sizeof out, m))) return Status::kOk;
  if (FaultPlan::in(fp.late_from, fp.late_count, c)) {
    if (held_due_ns_ >= 0) (void)carrier_.send(held_, held_size_);  // the previous late one goes now
    for (std::size_t k = 0; k < m; ++k) held_[k] = out[k];
    held_size_ = m;
    held_due_ns_ = drives_.now_ns() + fp.late_delay_ns;
    return Status::kOk;
  }
  return carrier_.send(out, m);
}

}  // namespace coop::tools
