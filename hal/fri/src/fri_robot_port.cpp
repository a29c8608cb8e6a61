// The FRI robot port (fri_robot_port.hpp, docs/fri.md).
#include "coop/hal/fri/fri_robot_port.hpp"

#include <cmath>

#include "coop/hal/fri/fri_codec.hpp"

namespace coop::hal::fri {
namespace {

constexpr std::uint32_t kCommandFlags = cmd_flags::kJntPos | cmd_flags::kJntTrq | cmd_flags::kJntStiff |
                                        cmd_flags::kJntDamp;
constexpr int kMaxWaits = 256;           // bounded loop in read()
constexpr int kMaxDrainPerArm = 32;      // datagrams taken per arm and pass
constexpr std::uint8_t kImplausibleAccept = 3;  // after this many in a row, follow the measurement

double clamp(double x, double lo, double hi) noexcept { return x < lo ? lo : (x > hi ? hi : x); }
float to_f32(double x) noexcept { return static_cast<float>(x); }

}  // namespace

const char* to_string(FriPortPhase phase) noexcept {
  switch (phase) {
    case FriPortPhase::kWaitMonitor: return "wait-monitor";
    case FriPortPhase::kWaitQuality: return "wait-quality";
    case FriPortPhase::kSwitching: return "switching";
    case FriPortPhase::kCommanding: return "commanding";
    case FriPortPhase::kSafe: return "safe";
    case FriPortPhase::kStopping: return "stopping";
    case FriPortPhase::kStopped: return "stopped";
  }
  return "unknown";
}

FriRobotPort::FriRobotPort(FriTransport& transport, const FriPortConfig& config) noexcept
    : transport_(transport), config_(config) {
  if (!(config_.cycle_s > 0.0)) config_.cycle_s = 0.001;
  if (!(config_.receive_timeout_s > 0.0)) config_.receive_timeout_s = 1.5 * config_.cycle_s;
  if (config_.max_consecutive_bad_cycles == 0) config_.max_consecutive_bad_cycles = 1;
  if (config_.velocity_cutoff_Hz > 0.0) {
    const double tau = 1.0 / (2.0 * 3.14159265358979323846 * config_.velocity_cutoff_Hz);
    velocity_alpha_ = config_.cycle_s / (config_.cycle_s + tau);
  }
  for (Arm& a : arm_) a.seq.configure(config_.max_sequence_jump, config_.resync_after);
}

void FriRobotPort::process(std::size_t index, const std::uint8_t* data, std::size_t size) noexcept {
  Arm& a = arm_[index];
  FriArmCounters& c = a.counters;
  ++c.received;
  const Status decoded = decode_measurement(data, size, scratch_);
  if (!ok(decoded)) {
    count_decode_failure(c, decoded);
    return;
  }
  const std::uint16_t seq = scratch_.head.send_seq_count;
  const bool had_history = a.seq.has_last();
  SequenceVerdict v = a.seq.peek(seq);
  if (v == SequenceVerdict::kDuplicate) {
    ++c.duplicate;
    return;
  }
  double dt = double(scratch_.intf.desired_msr_sample_time_s);
  if (!(dt > 0.0 && dt <= 0.1)) dt = config_.cycle_s;
  if (v == SequenceVerdict::kNext && a.have_q) {
    // plausibility: no joint faster than qd_plausible_max over the sequence step (corrupted bytes that
    // still decode, e.g. a flipped mantissa bit of a position)
    // still decode, e.g. a flipped mantissa bit of a position), and no joint farther from where its last
    // velocity takes it than qdd_plausible_max allows
    const int step = sequence_delta(a.seq.last(), seq);
    const double h = dt * double(step);
    const double reach = config_.qd_plausible_max * h + 1e-4;
    const double off_prediction = 1.5 * config_.qdd_plausible_max * h * h + 1e-4;
    bool plausible = true;
    for (std::size_t j = 0; j < kJoints; ++j) {
      const double q_new = double(scratch_.data.msr_jnt_pos[j]);
      const Eigen::Index i = Eigen::Index(j);
      if (std::fabs(q_new - a.q(i)) > reach) plausible = false;
      if (a.have_qd_raw && std::fabs(q_new - (a.q(i) + a.qd_raw(i) * h)) > off_prediction) plausible = false;
    }
    if (!plausible) {
      ++c.implausible;
      if (++a.implausible_run < kImplausibleAccept) return;
      a.have_q = false;  // follow it: the history was the bad one
      a.have_qd_raw = false;
    }
  }
  v = a.seq.classify(seq);
  if (v == SequenceVerdict::kReordered) {
    ++c.reordered;
    return;
  }
  if (v == SequenceVerdict::kJump) {
    ++c.implausible;
    return;
  }
  if (v == SequenceVerdict::kFirst && had_history) ++c.resyncs;
  const std::uint16_t step = a.seq.last_step();
  if (v == SequenceVerdict::kNext && step > 1) c.lost += std::uint64_t(step - 1);
  if (a.fresh) ++c.late;  // the one accepted before in this cycle was never answered
  ++c.accepted;
  a.implausible_run = 0;
  a.msr = scratch_;
  Vec7 q;
  for (std::size_t j = 0; j < kJoints; ++j) q(Eigen::Index(j)) = double(a.msr.data.msr_jnt_pos[j]);
  if (a.have_q && v == SequenceVerdict::kNext && step > 0) {
    const Vec7 raw = (q - a.q) / (dt * double(step));
    a.qd = velocity_alpha_ * raw + (1.0 - velocity_alpha_) * a.qd;
    a.qd_raw = raw;
    a.have_qd_raw = true;
  } else {
    a.qd.setZero();
    a.have_qd_raw = false;
  }
  a.q = q;
  a.have_q = true;
  a.fresh = true;
  const std::uint32_t miss = a.msr.intf.stat.miss_counter;
  if (a.have_miss_counter) a.pending_krc_miss += std::uint32_t(miss - a.last_miss_counter);
  a.last_miss_counter = miss;
  a.have_miss_counter = true;
}

Status FriRobotPort::read(RobotState& state) noexcept {
  if (cycle_open_) ++counters_.missed_writes;  // the previous cycle was never written
  cycle_open_ = false;
  for (Arm& a : arm_) a.fresh = false;
  const std::uint64_t period_ns = std::uint64_t(config_.cycle_s * 1e9);
  const std::uint64_t timeout_ns = std::uint64_t(config_.receive_timeout_s * 1e9);
  const std::uint64_t start_ns = transport_.now_ns();
  const std::uint64_t deadline = have_ref_ ? cycle_ref_ns_ + timeout_ns : start_ns + timeout_ns;
  bool got_first = false;
  std::uint64_t first_ns = 0;
  std::uint8_t buffer[kMeasurementSize + 64];
  for (int pass = 0; pass < kMaxWaits; ++pass) {
    for (std::size_t i = 0; i < kArms; ++i) {
      for (int k = 0; k < kMaxDrainPerArm; ++k) {
        std::size_t size = 0;
        if (!ok(transport_.receive(i, buffer, sizeof buffer, size))) break;
        process(i, buffer, size);  // a longer datagram is cut but rejected by its size alone
        if (arm_[i].fresh && !got_first) {
          got_first = true;
          first_ns = transport_.now_ns();
        }
      }
    }
    if (arm_[0].fresh && arm_[1].fresh) break;
    if (transport_.now_ns() >= deadline) break;
    transport_.wait_until(deadline);
  }
  if (got_first) {
    cycle_ref_ns_ = first_ns;
  } else {
    cycle_ref_ns_ = have_ref_ ? cycle_ref_ns_ + period_ns : transport_.now_ns();
  }
  have_ref_ = true;
  for (std::size_t i = 0; i < kArms; ++i) end_cycle(i);
  advance_phase();
  fill_state(state);
  ++counters_.cycles;
  ++cycle_;
  cycle_open_ = true;
  return phase_ == FriPortPhase::kSafe ? Status::kWrongState : Status::kOk;
}

void FriRobotPort::end_cycle(std::size_t index) noexcept {
  Arm& a = arm_[index];
  FriArmCounters& c = a.counters;
  bool bad = false;
  if (!a.fresh) {
    ++c.timeouts;
    bad = true;
  } else {
    if (int(a.msr.intf.quality) < int(config_.min_command_quality)) {
      ++c.low_quality;
      bad = true;
    }
    if (phase_ == FriPortPhase::kCommanding && a.msr.intf.state != FriState::kCommand) {
      ++c.not_commanding;
      bad = true;
    }
    // answers the KRC missed are counted, not judged here: the KRC judges them (quality -> MONITOR,
    // which is a bad cycle above), and a measurement outage would otherwise count twice
    c.krc_missed += a.pending_krc_miss;
    a.pending_krc_miss = 0;
  }
  if (bad) {
    ++c.bad_cycles;
    ++c.consecutive_bad;
    if (c.consecutive_bad > c.max_consecutive_bad) c.max_consecutive_bad = c.consecutive_bad;
  } else {
    c.consecutive_bad = 0;
  }
}

void FriRobotPort::advance_phase() noexcept {
  const bool both = arm_[0].fresh && arm_[1].fresh;
  auto state_is = [&](FriState s) {
    return arm_[0].msr.intf.state == s && arm_[1].msr.intf.state == s;
  };
  switch (phase_) {
    case FriPortPhase::kWaitMonitor: {
      const auto up = [&](std::size_t i) {
        return arm_[i].msr.intf.state == FriState::kMonitor || arm_[i].msr.intf.state == FriState::kCommand;
      };
      if (both && up(0) && up(1)) {
        phase_ = FriPortPhase::kWaitQuality;
        phase_cycles_ = 0;
      }
      break;
    }
    case FriPortPhase::kWaitQuality: {
      const int need = int(config_.start_quality);
      if (both && int(arm_[0].msr.intf.quality) >= need && int(arm_[1].msr.intf.quality) >= need) {
        ++phase_cycles_;
      } else if (arm_[0].fresh || arm_[1].fresh) {
        phase_cycles_ = 0;
      }
      if (phase_cycles_ >= config_.start_quality_cycles) {
        phase_ = FriPortPhase::kSwitching;
        phase_cycles_ = 0;
      }
      break;
    }
    case FriPortPhase::kSwitching:
      if (both && state_is(FriState::kCommand)) {
        ++phase_cycles_;
      } else if (arm_[0].fresh || arm_[1].fresh) {
        phase_cycles_ = 0;
      }
      if (phase_cycles_ >= config_.switch_cycles) {
        phase_ = FriPortPhase::kCommanding;
        phase_cycles_ = 0;
        for (Arm& a : arm_) a.counters.consecutive_bad = a.counters.max_consecutive_bad = 0;
      }
      break;
    case FriPortPhase::kCommanding:
      for (const Arm& a : arm_)
        if (a.counters.consecutive_bad >= config_.max_consecutive_bad_cycles) {
          enter_safe_state();
          break;
        }
      break;
    case FriPortPhase::kStopping:
      if (both && state_is(FriState::kMonitor)) {
        phase_ = FriPortPhase::kStopped;
        break;
      }
      for (const Arm& a : arm_)  // the link lost while the KRCs stop: the safe state, as when commanding
        if (a.counters.consecutive_bad >= config_.max_consecutive_bad_cycles) {
          enter_safe_state();
          break;
        }
      break;
    case FriPortPhase::kSafe:
    case FriPortPhase::kStopped: break;
  }
}

void FriRobotPort::enter_safe_state() noexcept {
  if (phase_ == FriPortPhase::kSafe) return;
  phase_ = FriPortPhase::kSafe;
  phase_cycles_ = 0;
  ++counters_.safe_entries;
  for (Arm& a : arm_) a.q_hold = a.q;
}

Status FriRobotPort::request_stop() noexcept {
  if (phase_ == FriPortPhase::kSafe) {
    const bool out = arm_[0].msr.intf.state != FriState::kCommand && arm_[1].msr.intf.state != FriState::kCommand;
    return out ? Status::kOk : Status::kBusy;
  }
  if (phase_ != FriPortPhase::kStopping && phase_ != FriPortPhase::kStopped) {
    phase_ = FriPortPhase::kStopping;
    phase_cycles_ = 0;
  }
  return phase_ == FriPortPhase::kStopped ? Status::kOk : Status::kBusy;
}

Status FriRobotPort::reenable() noexcept {
  if (phase_ != FriPortPhase::kSafe && phase_ != FriPortPhase::kStopped) return Status::kWrongState;
  phase_ = FriPortPhase::kWaitMonitor;
  phase_cycles_ = 0;
  ++counters_.reenables;
  for (Arm& a : arm_) a.counters.consecutive_bad = 0;
  return Status::kOk;
}

bool FriRobotPort::arm_commanding(std::size_t i) const noexcept {
  const Arm& a = arm_[i];
  // while stopping, an arm still in COMMAND keeps the controller's torque (it holds the plate) until its KRC
  // has called friStop
  const bool sending = phase_ == FriPortPhase::kCommanding || phase_ == FriPortPhase::kStopping;
  return sending && a.fresh && a.msr.intf.state == FriState::kCommand &&
         int(a.msr.intf.quality) >= int(config_.min_command_quality);
}

void FriRobotPort::fill_state(RobotState& state) const noexcept {
  std::uint64_t krc_missed = 0;
  for (std::size_t i = 0; i < kArms; ++i) {
    const Arm& a = arm_[i];
    ArmMeasurement& m = state.arm[i];
    m.q = a.q;
    m.qd = a.qd;
    for (std::size_t j = 0; j < kJoints; ++j) {
      m.tau_measured(Eigen::Index(j)) = double(a.msr.data.msr_jnt_trq[j]);
      m.tau_external(Eigen::Index(j)) = double(a.msr.data.est_ext_jnt_trq[j]);
    }
    m.has_tau_measured = a.have_q;
    m.has_tau_external = a.have_q;
    if (phase_ == FriPortPhase::kSafe) {
      m.status = ArmStatus::kFault;
    } else if (!a.fresh) {
      m.status = ArmStatus::kOffline;
    } else if (arm_commanding(i)) {
      m.status = ArmStatus::kCommanding;
    } else {
      m.status = ArmStatus::kMonitoring;
    }
    if (a.counters.krc_missed > krc_missed) krc_missed = a.counters.krc_missed;
  }
  state.time_s = double(cycle_) * config_.cycle_s;
  state.cycle = cycle_;
  state.missed_cycles = std::uint32_t(counters_.missed_writes + counters_.rejected_writes + krc_missed);
}

Status FriRobotPort::write(const RobotCommand& command) noexcept {
  if (!cycle_open_) return Status::kWrongState;
  cycle_open_ = false;
  Status result = Status::kOk;
  Vec14 tau = command.tau;
  if (!tau.allFinite()) {
    ++counters_.rejected_writes;
    tau = held_tau_;
    result = Status::kNonFinite;
  } else {
    bool saturated = false;
    for (Eigen::Index j = 0; j < Eigen::Index(hal::kJoints); ++j) {
      const double lim = config_.tau_max(j);
      if (tau(j) > lim || tau(j) < -lim) {
        tau(j) = clamp(tau(j), -lim, lim);
        saturated = true;
      }
    }
    if (saturated) {
      ++counters_.saturated_writes;
      result = Status::kSaturated;
    }
    held_tau_ = tau;
  }
  for (std::size_t i = 0; i < kArms; ++i) {
    if (!arm_[i].fresh) continue;  // nothing to answer
    if (arm_commanding(i)) {
      Vec7 add = tau.segment<kJoints>(Eigen::Index(kJoints * i));
      if (config_.subtract_reported_gravity)
        for (std::size_t j = 0; j < kJoints; ++j) add(Eigen::Index(j)) -= double(arm_[i].msr.data.gravity[j]);
      send_answer(i, &add);
    } else {
      send_answer(i, nullptr);
    }
  }
  return result;
}

void FriRobotPort::send_answer(std::size_t i, const Vec7* add_torque) noexcept {
  Arm& a = arm_[i];
  FriCommand& c = a.cmd;
  c.head.send_seq_count = a.answer_seq;
  c.head.refl_seq_count = a.msr.head.send_seq_count;
  c.krl = FriKrlData{};
  c.krl.bool_data = (phase_ == FriPortPhase::kSwitching || phase_ == FriPortPhase::kCommanding)
                        ? kKrlBoolStartRequest
                        : std::uint16_t(0);
  FriCommandData& d = c.cmd;
  d = FriCommandData{};
  d.cmd_flags = kCommandFlags;
  const bool safe = phase_ == FriPortPhase::kSafe;
  for (std::size_t j = 0; j < kJoints; ++j) {
    const Eigen::Index jj = Eigen::Index(j);
    const double qmax = config_.q_max(jj);
    const double q = safe ? a.q_hold(jj) : a.q(jj);
    d.jnt_pos[j] = to_f32(clamp(q, -qmax, qmax));
    d.jnt_stiffness[j] = safe ? to_f32(config_.hold_stiffness_Nmprad) : 0.0f;
    d.jnt_damping[j] = safe ? to_f32(config_.hold_damping) : 0.0f;
    double add = 0.0;
    if (!safe && add_torque != nullptr) {
      const double lim = config_.tau_max(Eigen::Index(kJoints * i + j));
      add = clamp((*add_torque)(jj), -lim, lim);
    }
    d.add_jnt_trq[j] = to_f32(add);
  }
  for (std::size_t k = 0; k < kCartFrame; ++k) d.cart_pos[k] = a.msr.data.msr_cart_pos[k];
  std::uint8_t buffer[kCommandSize];
  std::size_t written = 0;
  if (!ok(encode_command(c, buffer, sizeof buffer, written)) || !ok(transport_.send(i, buffer, written))) {
    ++a.counters.send_errors;
    return;
  }
  ++a.answer_seq;
  ++a.counters.commands_sent;
}

}  // namespace coop::hal::fri
