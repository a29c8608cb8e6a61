// FRI datagram codec (fri_codec.hpp). Every field is written and read explicitly at its offset.
#include "coop/hal/fri/fri_codec.hpp"

#include <cstring>

namespace coop::hal::fri {
namespace {

// ---- primitive little-endian access -------------------------------------------------------------
void put_u16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = std::uint8_t(v & 0xFFu);
  p[1] = std::uint8_t(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  p[0] = std::uint8_t(v & 0xFFu);
  p[1] = std::uint8_t((v >> 8) & 0xFFu);
  p[2] = std::uint8_t((v >> 16) & 0xFFu);
  p[3] = std::uint8_t(v >> 24);
}
std::uint16_t get_u16(const std::uint8_t* p) noexcept { return std::uint16_t(p[0] | (p[1] << 8)); }
std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) |
         (std::uint32_t(p[3]) << 24);
}
std::uint32_t float_bits(float f) noexcept {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}
float bits_float(std::uint32_t u) noexcept {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}
bool finite_bits(std::uint32_t u) noexcept { return (u & 0x7F800000u) != 0x7F800000u; }
bool finite(float f) noexcept { return finite_bits(float_bits(f)); }

// ---- writer / reader over one datagram (offsets explicit at every call) ---------------------------
struct Writer {
  std::uint8_t* base;
  void u16(std::size_t at, std::uint16_t v) const noexcept { put_u16(base + at, v); }
  void u32(std::size_t at, std::uint32_t v) const noexcept { put_u32(base + at, v); }
  void i32(std::size_t at, std::int32_t v) const noexcept { put_u32(base + at, std::uint32_t(v)); }
  void f32(std::size_t at, float v) const noexcept { put_u32(base + at, float_bits(v)); }
  template <std::size_t N>
  void f32s(std::size_t at, const float (&v)[N]) const noexcept {
    for (std::size_t i = 0; i < N; ++i) f32(at + 4 * i, v[i]);
  }
};

struct Reader {
  const std::uint8_t* base;
  std::uint16_t u16(std::size_t at) const noexcept { return get_u16(base + at); }
  std::uint32_t u32(std::size_t at) const noexcept { return get_u32(base + at); }
  std::int32_t i32(std::size_t at) const noexcept { return std::int32_t(get_u32(base + at)); }
  float f32(std::size_t at) const noexcept { return bits_float(get_u32(base + at)); }
  template <std::size_t N>
  void f32s(std::size_t at, float (&v)[N]) const noexcept {
    for (std::size_t i = 0; i < N; ++i) v[i] = f32(at + 4 * i);
  }
  /// All floats in [at, at + 4 n) finite.
  bool finite_run(std::size_t at, std::size_t n) const noexcept {
    for (std::size_t i = 0; i < n; ++i)
      if (!finite_bits(u32(at + 4 * i))) return false;
    return true;
  }
};

template <std::size_t N>
bool all_finite(const float (&v)[N]) noexcept {
  for (std::size_t i = 0; i < N; ++i)
    if (!finite(v[i])) return false;
  return true;
}

// ---- common parts ------------------------------------------------------------------------------------
void write_header(const Writer& w, const FriHeader& h, std::uint16_t size, std::uint16_t id) noexcept {
  w.u16(offset::kSendSeq, h.send_seq_count);
  w.u16(offset::kReflSeq, h.refl_seq_count);
  w.u16(offset::kPacketSize, size);
  w.u16(offset::kDatagramId, id);
}
void read_header(const Reader& r, FriHeader& h) noexcept {
  h.send_seq_count = r.u16(offset::kSendSeq);
  h.refl_seq_count = r.u16(offset::kReflSeq);
  h.packet_size = r.u16(offset::kPacketSize);
  h.datagram_id = r.u16(offset::kDatagramId);
}
void write_krl(const Writer& w, const FriKrlData& k) noexcept {
  w.f32s(offset::kKrlReal, k.real_data);
  for (std::size_t i = 0; i < kUserSize; ++i) w.i32(offset::kKrlInt + 4 * i, k.int_data[i]);
  w.u16(offset::kKrlBool, k.bool_data);
  w.u16(offset::kKrlFill, k.fill);
}
void read_krl(const Reader& r, FriKrlData& k) noexcept {
  r.f32s(offset::kKrlReal, k.real_data);
  for (std::size_t i = 0; i < kUserSize; ++i) k.int_data[i] = r.i32(offset::kKrlInt + 4 * i);
  k.bool_data = r.u16(offset::kKrlBool);
  k.fill = r.u16(offset::kKrlFill);
}

/// Checks common to both kinds up to the packetSize field (see the header's order).
Status check_frame(const std::uint8_t* data, std::size_t size, std::size_t expected_size,
                   std::uint16_t expected_id) noexcept {
  if (data == nullptr || size < 8) return Status::kTruncated;
  const Reader r{data};
  if (r.u16(offset::kDatagramId) != expected_id) return Status::kBadId;
  if (size < expected_size) return Status::kTruncated;
  if (size > expected_size) return Status::kBadSize;
  if (r.u16(offset::kPacketSize) != expected_size) return Status::kBadLength;
  return Status::kOk;
}

bool valid_state_wire(std::uint16_t v) noexcept { return v == 0xFFFFu || v <= 2u; }
bool valid_quality_wire(std::uint16_t v) noexcept { return v == 0xFFFFu || v <= 3u; }
bool valid_state(FriState s) noexcept { return int(s) >= -1 && int(s) <= 2; }
bool valid_quality(FriQuality q) noexcept { return int(q) >= -1 && int(q) <= 3; }

}  // namespace

// ================================ measurement ================================================
Status encode_measurement(const FriMeasurement& m, std::uint8_t* buffer, std::size_t capacity,
                          std::size_t& written) noexcept {
  written = 0;
  if (buffer == nullptr || capacity < kMeasurementSize) return Status::kCapacityExceeded;
  const FriInterfaceState& s = m.intf;
  const FriRobotData& d = m.data;
  if (!all_finite(m.krl.real_data) || !finite(s.timestamp_s) || !finite(s.desired_msr_sample_time_s) ||
      !finite(s.desired_cmd_sample_time_s) || !finite(s.safety_limits) || !finite(s.stat.answer_rate) ||
      !finite(s.stat.latency_s) || !finite(s.stat.jitter_s) || !finite(s.stat.miss_rate) ||
      !all_finite(m.robot.temperature) || !all_finite(d.msr_jnt_pos) || !all_finite(d.msr_cart_pos) ||
      !all_finite(d.cmd_jnt_pos) || !all_finite(d.cmd_jnt_pos_fri_offset) || !all_finite(d.cmd_cart_pos) ||
      !all_finite(d.cmd_cart_pos_fri_offset) || !all_finite(d.msr_jnt_trq) || !all_finite(d.est_ext_jnt_trq) ||
      !all_finite(d.est_ext_tcp_ft) || !all_finite(d.jacobian) || !all_finite(d.mass_matrix) ||
      !all_finite(d.gravity))
    return Status::kNonFinite;
  if (!valid_state(s.state) || !valid_quality(s.quality)) return Status::kOutOfRange;

  const Writer w{buffer};
  write_header(w, m.head, std::uint16_t(kMeasurementSize), kMeasurementId);
  write_krl(w, m.krl);
  w.f32(offset::kTimestamp, s.timestamp_s);
  w.u16(offset::kState, std::uint16_t(std::int16_t(s.state)));
  w.u16(offset::kQuality, std::uint16_t(std::int16_t(s.quality)));
  w.f32(offset::kMsrSampleTime, s.desired_msr_sample_time_s);
  w.f32(offset::kCmdSampleTime, s.desired_cmd_sample_time_s);
  w.f32(offset::kSafetyLimits, s.safety_limits);
  w.f32(offset::kAnswerRate, s.stat.answer_rate);
  w.f32(offset::kLatency, s.stat.latency_s);
  w.f32(offset::kJitter, s.stat.jitter_s);
  w.f32(offset::kMissRate, s.stat.miss_rate);
  w.u32(offset::kMissCounter, s.stat.miss_counter);
  w.u16(offset::kPower, m.robot.power);
  w.u16(offset::kControl, m.robot.control);
  w.u16(offset::kError, m.robot.error);
  w.u16(offset::kWarning, m.robot.warning);
  w.f32s(offset::kTemperature, m.robot.temperature);
  w.f32s(offset::kMsrJntPos, d.msr_jnt_pos);
  w.f32s(offset::kMsrCartPos, d.msr_cart_pos);
  w.f32s(offset::kCmdJntPos, d.cmd_jnt_pos);
  w.f32s(offset::kCmdJntPosFriOffset, d.cmd_jnt_pos_fri_offset);
  w.f32s(offset::kCmdCartPos, d.cmd_cart_pos);
  w.f32s(offset::kCmdCartPosFriOffset, d.cmd_cart_pos_fri_offset);
  w.f32s(offset::kMsrJntTrq, d.msr_jnt_trq);
  w.f32s(offset::kEstExtJntTrq, d.est_ext_jnt_trq);
  w.f32s(offset::kEstExtTcpFt, d.est_ext_tcp_ft);
  w.f32s(offset::kJacobian, d.jacobian);
  w.f32s(offset::kMassMatrix, d.mass_matrix);
  w.f32s(offset::kGravity, d.gravity);
  written = kMeasurementSize;
  return Status::kOk;
}

Status decode_measurement(const std::uint8_t* data, std::size_t size, FriMeasurement& m) noexcept {
  const Status frame = check_frame(data, size, kMeasurementSize, kMeasurementId);
  if (!ok(frame)) return frame;
  const Reader r{data};
  // Validate everything before writing anything: the floats of the KRL data, the interface state (the
  // timestamp and the seven floats from the sample times to the miss rate), the temperatures, robot data.
  if (!r.finite_run(offset::kKrlReal, kUserSize) || !r.finite_run(offset::kTimestamp, 1) ||
      !r.finite_run(offset::kMsrSampleTime, 7) || !r.finite_run(offset::kTemperature, kJoints) ||
      !r.finite_run(offset::kMsrJntPos, 175))
    return Status::kNonFinite;
  if (!valid_state_wire(r.u16(offset::kState)) || !valid_quality_wire(r.u16(offset::kQuality)))
    return Status::kOutOfRange;

  read_header(r, m.head);
  read_krl(r, m.krl);
  FriInterfaceState& s = m.intf;
  s.timestamp_s = r.f32(offset::kTimestamp);
  s.state = FriState(std::int16_t(r.u16(offset::kState)));
  s.quality = FriQuality(std::int16_t(r.u16(offset::kQuality)));
  s.desired_msr_sample_time_s = r.f32(offset::kMsrSampleTime);
  s.desired_cmd_sample_time_s = r.f32(offset::kCmdSampleTime);
  s.safety_limits = r.f32(offset::kSafetyLimits);
  s.stat.answer_rate = r.f32(offset::kAnswerRate);
  s.stat.latency_s = r.f32(offset::kLatency);
  s.stat.jitter_s = r.f32(offset::kJitter);
  s.stat.miss_rate = r.f32(offset::kMissRate);
  s.stat.miss_counter = r.u32(offset::kMissCounter);
  m.robot.power = r.u16(offset::kPower);
  m.robot.control = r.u16(offset::kControl);
  m.robot.error = r.u16(offset::kError);
  m.robot.warning = r.u16(offset::kWarning);
  r.f32s(offset::kTemperature, m.robot.temperature);
  FriRobotData& d = m.data;
  r.f32s(offset::kMsrJntPos, d.msr_jnt_pos);
  r.f32s(offset::kMsrCartPos, d.msr_cart_pos);
  r.f32s(offset::kCmdJntPos, d.cmd_jnt_pos);
  r.f32s(offset::kCmdJntPosFriOffset, d.cmd_jnt_pos_fri_offset);
  r.f32s(offset::kCmdCartPos, d.cmd_cart_pos);
  r.f32s(offset::kCmdCartPosFriOffset, d.cmd_cart_pos_fri_offset);
  r.f32s(offset::kMsrJntTrq, d.msr_jnt_trq);
  r.f32s(offset::kEstExtJntTrq, d.est_ext_jnt_trq);
  r.f32s(offset::kEstExtTcpFt, d.est_ext_tcp_ft);
  r.f32s(offset::kJacobian, d.jacobian);
  r.f32s(offset::kMassMatrix, d.mass_matrix);
  r.f32s(offset::kGravity, d.gravity);
  return Status::kOk;
}

// ================================ command ====================================================
Status encode_command(const FriCommand& c, std::uint8_t* buffer, std::size_t capacity,
                      std::size_t& written) noexcept {
  written = 0;
  if (buffer == nullptr || capacity < kCommandSize) return Status::kCapacityExceeded;
  const FriCommandData& d = c.cmd;
  if (!all_finite(c.krl.real_data) || !all_finite(d.jnt_pos) || !all_finite(d.cart_pos) ||
      !all_finite(d.add_jnt_trq) || !all_finite(d.add_tcp_ft) || !all_finite(d.jnt_stiffness) ||
      !all_finite(d.jnt_damping) || !all_finite(d.cart_stiffness) || !all_finite(d.cart_damping))
    return Status::kNonFinite;
  if ((d.cmd_flags & ~cmd_flags::kAll) != 0) return Status::kOutOfRange;
  const Writer w{buffer};
  write_header(w, c.head, std::uint16_t(kCommandSize), kCommandId);
  write_krl(w, c.krl);
  w.u32(offset::kCmdFlags, d.cmd_flags);
  w.f32s(offset::kJntPos, d.jnt_pos);
  w.f32s(offset::kCartPos, d.cart_pos);
  w.f32s(offset::kAddJntTrq, d.add_jnt_trq);
  w.f32s(offset::kAddTcpFt, d.add_tcp_ft);
  w.f32s(offset::kJntStiffness, d.jnt_stiffness);
  w.f32s(offset::kJntDamping, d.jnt_damping);
  w.f32s(offset::kCartStiffness, d.cart_stiffness);
  w.f32s(offset::kCartDamping, d.cart_damping);
  written = kCommandSize;
  return Status::kOk;
}

Status decode_command(const std::uint8_t* data, std::size_t size, FriCommand& c) noexcept {
  const Status frame = check_frame(data, size, kCommandSize, kCommandId);
  if (!ok(frame)) return frame;
  const Reader r{data};
  // floats: KRL real data, then everything after cmdFlags (58 floats)
  if (!r.finite_run(offset::kKrlReal, kUserSize) || !r.finite_run(offset::kJntPos, 58)) return Status::kNonFinite;
  if ((r.u32(offset::kCmdFlags) & ~cmd_flags::kAll) != 0) return Status::kOutOfRange;
  read_header(r, c.head);
  read_krl(r, c.krl);
  FriCommandData& d = c.cmd;
  d.cmd_flags = r.u32(offset::kCmdFlags);
  r.f32s(offset::kJntPos, d.jnt_pos);
  r.f32s(offset::kCartPos, d.cart_pos);
  r.f32s(offset::kAddJntTrq, d.add_jnt_trq);
  r.f32s(offset::kAddTcpFt, d.add_tcp_ft);
  r.f32s(offset::kJntStiffness, d.jnt_stiffness);
  r.f32s(offset::kJntDamping, d.jnt_damping);
  r.f32s(offset::kCartStiffness, d.cart_stiffness);
  r.f32s(offset::kCartDamping, d.cart_damping);
  return Status::kOk;
}

Status peek_header(const std::uint8_t* data, std::size_t size, FriHeader& head) noexcept {
  if (data == nullptr || size < 8) return Status::kTruncated;
  read_header(Reader{data}, head);
  return Status::kOk;
}

const char* to_string(FriState state) noexcept {
  switch (state) {
    case FriState::kInvalid: return "invalid";
    case FriState::kOff: return "off";
    case FriState::kMonitor: return "monitor";
    case FriState::kCommand: return "command";
  }
  return "unknown";
}

const char* to_string(FriQuality quality) noexcept {
  switch (quality) {
    case FriQuality::kInvalid: return "invalid";
    case FriQuality::kUnacceptable: return "unacceptable";
    case FriQuality::kBad: return "bad";
    case FriQuality::kOk: return "ok";
    case FriQuality::kPerfect: return "perfect";
  }
  return "unknown";
}

}  // namespace coop::hal::fri
