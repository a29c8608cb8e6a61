// The emulated KRC (krc_emulator.hpp).
#include "krc_emulator.hpp"

#include <cmath>
#include <cstring>

#include "coop/model/algorithms.hpp"

namespace coop::fri_sim {
namespace {

using namespace hal::fri;

float f32(double x) { return static_cast<float>(x); }

}  // namespace

std::uint64_t KrcEmulator::next_random() noexcept {  // splitmix64
  std::uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
double KrcEmulator::uniform() noexcept { return double(next_random() >> 11) * (1.0 / 9007199254740992.0); }

Status KrcEmulator::configure(hal::sim::Plant& plant, const BimanualModel& model,
                              const KrcEmulatorConfig& config) noexcept {
  if (!(config.cycle_s > 0.0) || !(config.cycle_s < 0.1)) return Status::kInvalidArgument;
  plant_ = &plant;
  config_ = config;
  for (std::size_t a = 0; a < 2; ++a) {
    model_[a] = model.arm[a];
    Status s = set_payload(model_[a], RigidBodyInertia{});  // the KRC knows the bare arm
    if (!ok(s)) return s;
  }
  configured_ = true;
  return Status::kOk;
}

Status KrcEmulator::reset(const Vec14& q) noexcept {
  if (!configured_) return Status::kWrongState;
  const Status s = plant_->reset(q);
  if (!ok(s)) return s;
  for (std::size_t a = 0; a < 2; ++a) {
    arm_[a] = Arm{};
    arm_[a].q_latch = q.segment<7>(Eigen::Index(7 * a));
  }
  for (Outgoing& o : outbox_) o.used = false;
  order_ = 0;
  cycle_ = 0;
  tau_motor_.setZero();
  add_applied_.setZero();
  rng_ = config_.faults.seed;
  return Status::kOk;
}

void KrcEmulator::on_command(std::size_t a, const std::uint8_t* data, std::size_t size, double now_s) noexcept {
  if (a >= 2) return;
  Arm& arm = arm_[a];
  ++arm.stats.cmd_received;
  if (config_.faults.command_loss_rate > 0.0 && ((config_.faults.arm_mask >> a) & 1u) &&
      uniform() < config_.faults.command_loss_rate) {
    ++arm.stats.cmd_lost;
    return;
  }
  FriCommand c;
  if (!ok(decode_command(data, size, c))) {
    ++arm.stats.cmd_invalid;
    return;
  }
  if (!arm.sent_any || c.head.refl_seq_count != arm.last_sent) {
    ++arm.stats.cmd_late;
    return;
  }
  if (arm.pending_valid) {
    ++arm.stats.cmd_duplicate;
    return;
  }
  // what the KRC checks of a command
  const Vec7 q = plant_->state().q.segment<7>(Eigen::Index(7 * a));
  for (std::size_t j = 0; j < kJoints; ++j) {
    const Eigen::Index jj = Eigen::Index(j);
    const double add = double(c.cmd.add_jnt_trq[j]);
    const double pos = double(c.cmd.jnt_pos[j]);
    if (std::fabs(add) > arm.stats.max_abs_add_trq) arm.stats.max_abs_add_trq = std::fabs(add);
    if (std::fabs(add) > config_.tau_max(Eigen::Index(7 * a) + jj) || std::fabs(pos) > config_.q_max(jj) ||
        c.cmd.jnt_stiffness[j] < 0.0f || c.cmd.jnt_damping[j] < 0.0f)
      ++arm.stats.limit_violations;
    // the remote echoes the measured position, clipped to the software limits (a joint pushed past its
    // limit by the plant's soft stop is not a jump of the command)
    const double q_echo = std::fmin(std::fmax(q(jj), -config_.q_max(jj)), config_.q_max(jj));
    if (std::fabs(pos - q_echo) > config_.max_position_offset_rad &&
        (c.cmd.jnt_stiffness[j] > 0.0f || arm.state == FriState::kCommand))
      ++arm.stats.position_jumps;
  }
  arm.pending = c;
  arm.pending_valid = true;
  arm.pending_latency_s = now_s - arm.sent_time_s;
  if (arm.pending_latency_s > arm.stats.max_latency_s) arm.stats.max_latency_s = arm.pending_latency_s;
  if (latency_sink_ != nullptr) latency_sink_(latency_user_, a, arm.pending_latency_s);
  arm.request = (c.krl.bool_data & kKrlBoolStartRequest) != 0;
  if (arm.request) {
    arm.request_seen = true;
  }
}

void KrcEmulator::close_cycle(std::size_t a) noexcept {
  Arm& arm = arm_[a];
  if (!arm.sent_any) return;
  const bool answered = arm.pending_valid;
  arm.answered[arm.window_at] = answered;
  arm.latency[arm.window_at] = answered ? f32(arm.pending_latency_s) : 0.0f;
  arm.window_at = (arm.window_at + 1) % kWindow;
  if (answered) {
    if (arm.state == FriState::kCommand) {
      arm.active = arm.pending;
      ++arm.stats.cmd_applied;
    }
  } else {
    ++arm.stats.cmd_missing;
    ++arm.miss_counter;
  }
  arm.pending_valid = false;
  // statistics over the window (unfilled slots count as missed: quality builds up after friOpen)
  std::size_t n_answered = 0;
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t i = 0; i < kWindow; ++i)
    if (arm.answered[i]) {
      ++n_answered;
      sum += double(arm.latency[i]);
      sum2 += double(arm.latency[i]) * double(arm.latency[i]);
    }
  const double rate = double(n_answered) / double(kWindow);
  const double mean = n_answered > 0 ? sum / double(n_answered) : 0.0;
  const double var = n_answered > 0 ? sum2 / double(n_answered) - mean * mean : 0.0;
  arm.answer_rate = f32(rate);
  arm.miss_rate = f32(1.0 - rate);
  arm.mean_latency = f32(mean);
  arm.jitter = f32(var > 0.0 ? std::sqrt(var) : 0.0);
  const KrcQualityLimits& L = config_.quality;
  const double miss = 1.0 - rate;
  const double lat = mean / config_.cycle_s;
  FriQuality q = FriQuality::kUnacceptable;
  if (miss <= L.bad_miss && lat <= L.bad_latency) q = FriQuality::kBad;
  if (miss <= L.ok_miss && lat <= L.ok_latency) q = FriQuality::kOk;
  if (miss <= L.perfect_miss && lat <= L.perfect_latency) q = FriQuality::kPerfect;
  const KrcFaults& f = config_.faults;
  if (f.force_quality >= -1 && cycle_ >= f.force_from_cycle && cycle_ < f.force_to_cycle &&
      ((f.arm_mask >> a) & 1u))
    q = FriQuality(f.force_quality);
  arm.quality = q;
}

void KrcEmulator::update_state(std::size_t a) noexcept {
  Arm& arm = arm_[a];
  const Vec7 q = plant_->state().q.segment<7>(Eigen::Index(7 * a));
  if (arm.state == FriState::kMonitor) {
    if (int(arm.quality) >= int(config_.start_quality) &&
        ((config_.auto_start && !arm.stopped_once) || arm.request)) {
      if (++arm.start_count >= config_.start_delay_cycles) {
        arm.state = FriState::kCommand;  // friStart()
        ++arm.stats.starts;
        arm.start_count = 0;
        // start from "hold here, nothing added" until the first answer in COMMAND
        arm.active = FriCommand{};
        for (std::size_t j = 0; j < kJoints; ++j) arm.active.cmd.jnt_pos[j] = f32(q(Eigen::Index(j)));
      }
    } else {
      arm.start_count = 0;
    }
  } else if (arm.state == FriState::kCommand) {
    // friStop: the quality fell, or the remote cleared its start request (with auto_start too, once the
    // remote has set it: the KRL program's WAIT FOR NOT $FRI_FRM_BOOL[1])
    const bool request_cleared = !arm.request && (!config_.auto_start || arm.request_seen);
    if (int(arm.quality) < int(FriQuality::kBad) || request_cleared) {
      arm.state = FriState::kMonitor;  // friStop(): the KRC holds the arm where it is
      arm.stopped_once = true;  // from now on friStart needs the remote's request (auto_start is the first start)
      arm.request_seen = false;
      arm.q_latch = q;
      ++arm.stats.stops;
    }
  }
}

Status KrcEmulator::tick(double now_s) noexcept {
  if (!configured_) return Status::kWrongState;
  now_s_ = now_s;
  for (std::size_t a = 0; a < 2; ++a) {
    close_cycle(a);
    update_state(a);
  }
  // the KRC's joint-impedance control of each arm over the plant's current state
  const hal::sim::PlantState& ps = plant_->state();
  ArmKinDyn kd[2];
  Vec14 tau = Vec14::Zero();
  add_applied_.setZero();
  for (std::size_t a = 0; a < 2; ++a) {
    const Vec7 q = ps.q.segment<7>(Eigen::Index(7 * a));
    const Vec7 qd = ps.qd.segment<7>(Eigen::Index(7 * a));
    Status s = compute_arm_tick(model_[a], data_[a], q, qd, kd[a]);
    if (!ok(s)) return s;
    Arm& arm = arm_[a];
    for (std::size_t j = 0; j < kJoints; ++j) {
      const Eigen::Index jj = Eigen::Index(j);
      double k = 0, d = 0, q_cmd = 0, add = 0;
      if (arm.state == FriState::kCommand) {
        const FriCommandData& c = arm.active.cmd;
        k = (c.cmd_flags & cmd_flags::kJntStiff) ? double(c.jnt_stiffness[j]) : 0.0;
        d = (c.cmd_flags & cmd_flags::kJntDamp) ? double(c.jnt_damping[j]) : 0.0;
        q_cmd = double(c.jnt_pos[j]);
        add = (c.cmd_flags & cmd_flags::kJntTrq) ? double(c.add_jnt_trq[j]) : 0.0;
      } else {
        k = config_.monitor_stiffness_Nmprad;
        d = config_.monitor_damping;
        q_cmd = arm.q_latch(jj);
      }
      const double lim = config_.tau_max(Eigen::Index(7 * a) + jj);
      add = add > lim ? lim : (add < -lim ? -lim : add);
      const double damping = d * 2.0 * std::sqrt(std::max(0.0, k * kd[a].H(jj, jj)));
      double t = k * (q_cmd - q(jj)) - damping * qd(jj) + add + kd[a].g(jj);
      t = t > lim ? lim : (t < -lim ? -lim : t);
      tau(Eigen::Index(7 * a) + jj) = t;
      add_applied_(Eigen::Index(7 * a) + jj) = add;
    }
    if (arm.state == FriState::kCommand) ++arm.stats.commanding_cycles;
  }
  if (hook_ != nullptr) hook_(hook_user_, *plant_, cycle_);
  Status s = plant_->step(tau);
  if (!ok(s)) return s;
  tau_motor_ = tau;
  // the new measurements
  const hal::sim::PlantState& after = plant_->state();
  for (std::size_t a = 0; a < 2; ++a) {
    const Vec7 q = after.q.segment<7>(Eigen::Index(7 * a));
    const Vec7 qd = after.qd.segment<7>(Eigen::Index(7 * a));
    Status k = compute_arm_tick(model_[a], data_[a], q, qd, kd[a]);
    if (!ok(k)) return k;
    if ((q.cwiseAbs() - config_.q_max).maxCoeff() > 0.0) ++arm_[a].stats.joint_limit_cycles;
    build_measurement(a, kd[a], scratch_);
    std::uint8_t bytes[kMeasurementSize];
    std::size_t n = 0;
    if (!ok(encode_measurement(scratch_, bytes, sizeof bytes, n))) return Status::kNonFinite;
    Arm& arm = arm_[a];
    arm.last_sent = scratch_.head.send_seq_count;
    arm.sent_any = true;
    arm.sent_time_s = now_s;
    ++arm.seq;
    queue(a, bytes, n);
  }
  ++cycle_;
  return Status::kOk;
}

void KrcEmulator::build_measurement(std::size_t a, const ArmKinDyn& kd, FriMeasurement& m) noexcept {
  const Arm& arm = arm_[a];
  const hal::sim::PlantState& ps = plant_->state();
  m = FriMeasurement{};
  m.head.send_seq_count = arm.seq;
  m.head.refl_seq_count = arm.pending.head.send_seq_count;
  m.intf.timestamp_s = f32(now_s_);
  m.intf.state = arm.state;
  m.intf.quality = arm.quality;
  m.intf.desired_msr_sample_time_s = f32(config_.cycle_s);
  m.intf.desired_cmd_sample_time_s = f32(config_.cycle_s);
  m.intf.safety_limits = 1.0f;
  m.intf.stat.answer_rate = arm.answer_rate;
  m.intf.stat.latency_s = arm.mean_latency;
  m.intf.stat.jitter_s = arm.jitter;
  m.intf.stat.miss_rate = arm.miss_rate;
  m.intf.stat.miss_counter = arm.miss_counter;
  m.robot.power = 0x7F;
  m.robot.control = std::uint16_t(FriControl::kJointImpedance);
  for (float& t : m.robot.temperature) t = 30.0f;
  // TCP frame and Jacobian in the arm's own base frame (the KRC's robot base), rows X Y Z RZ RY RX
  const Mat3 R_base = model_[a].base_b.R;
  const Mat3 R = R_base.transpose() * kd.tcp.R;
  const Vec3 p = R_base.transpose() * (kd.tcp.p - model_[a].base_b.p);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.data.msr_cart_pos[4 * r + c] = f32(R(r, c));
    m.data.msr_cart_pos[4 * r + 3] = f32(p(r));
  }
  Mat67 J;
  J.topRows<3>() = R_base.transpose() * kd.J.topRows<3>();
  J.bottomRows<3>() = R_base.transpose() * kd.J.bottomRows<3>();
  const int row_of[6] = {0, 1, 2, 5, 4, 3};  // X Y Z then RZ RY RX
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 7; ++c) m.data.jacobian[7 * r + c] = f32(J(row_of[r], c));
  for (int r = 0; r < 7; ++r)
    for (int c = 0; c < 7; ++c) m.data.mass_matrix[7 * r + c] = f32(kd.H(r, c));
  for (std::size_t j = 0; j < kJoints; ++j) {
    const Eigen::Index jj = Eigen::Index(j);
    const Eigen::Index k = Eigen::Index(7 * a) + jj;
    m.data.msr_jnt_pos[j] = f32(ps.q(k));
    m.data.cmd_jnt_pos[j] = arm.state == FriState::kCommand ? arm.active.cmd.jnt_pos[j] : f32(arm.q_latch(jj));
    m.data.msr_jnt_trq[j] = f32(tau_motor_(k));
    m.data.est_ext_jnt_trq[j] = f32(ps.tau_external(k));
    m.data.gravity[j] = f32(kd.g(jj));
  }
  for (std::size_t i = 0; i < kCartFrame; ++i) m.data.cmd_cart_pos[i] = m.data.msr_cart_pos[i];
}

void KrcEmulator::queue(std::size_t a, const std::uint8_t* bytes, std::size_t size) noexcept {
  Arm& arm = arm_[a];
  const KrcFaults& f = config_.faults;
  const bool hit = ((f.arm_mask >> a) & 1u) != 0;
  ++arm.stats.msr_sent;
  if (hit && f.burst_length > 0 && cycle_ >= f.burst_start_cycle && cycle_ < f.burst_start_cycle + f.burst_length) {
    ++arm.stats.msr_dropped;
    return;
  }
  if (hit && f.loss_rate > 0.0 && uniform() < f.loss_rate) {
    ++arm.stats.msr_dropped;
    return;
  }
  std::uint8_t copy[kMeasurementSize];
  std::memcpy(copy, bytes, size);
  std::uint64_t release = cycle_;
  std::uint64_t order = order_++;
  int copies = 1;
  if (hit) {
    if (f.truncate_rate > 0.0 && uniform() < f.truncate_rate) {
      size = std::size_t(next_random() % size);
      ++arm.stats.msr_truncated;
    }
    if (f.corrupt_rate > 0.0 && uniform() < f.corrupt_rate && size > 0) {
      const std::size_t at = std::size_t(next_random() % size);
      copy[at] = std::uint8_t(copy[at] ^ std::uint8_t(1u + next_random() % 255u));
      ++arm.stats.msr_corrupted;
    }
    if (f.delay_rate > 0.0 && uniform() < f.delay_rate) {
      release = cycle_ + f.delay_cycles;
      ++arm.stats.msr_delayed;
    } else if (f.reorder_rate > 0.0 && uniform() < f.reorder_rate) {
      release = cycle_ + 1;
      order = ~std::uint64_t(0) >> 1;  // after everything due in the next cycle
      ++arm.stats.msr_reordered;
    }
    if (f.duplicate_rate > 0.0 && uniform() < f.duplicate_rate) {
      copies = 2;
      ++arm.stats.msr_duplicated;
    }
  }
  for (int c = 0; c < copies; ++c) {
    Outgoing* slot = nullptr;
    for (Outgoing& o : outbox_)
      if (!o.used) {
        slot = &o;
        break;
      }
    if (slot == nullptr) {
      ++arm.stats.outbox_full;
      return;
    }
    slot->used = true;
    slot->arm = a;
    slot->release = release;
    slot->order = order + std::uint64_t(c);
    slot->size = size;
    std::memcpy(slot->bytes, copy, size);
  }
}

bool KrcEmulator::pop(std::size_t& a, std::uint8_t* buffer, std::size_t capacity, std::size_t& size) noexcept {
  // due: released in a cycle already ticked (cycle_ was incremented after queueing)
  Outgoing* best = nullptr;
  for (Outgoing& o : outbox_) {
    if (!o.used || o.release + 1 > cycle_) continue;
    if (best == nullptr || o.release < best->release || (o.release == best->release && o.order < best->order))
      best = &o;
  }
  if (best == nullptr) return false;
  a = best->arm;
  size = best->size < capacity ? best->size : capacity;
  std::memcpy(buffer, best->bytes, size);
  best->used = false;
  return true;
}

}  // namespace coop::fri_sim
