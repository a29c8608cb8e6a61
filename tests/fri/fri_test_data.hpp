// Random valid FRI datagrams for the tests (and the fuzzer's seed corpus writer).
#pragma once

#include <cstdint>
#include <random>

#include "coop/hal/fri/fri_protocol.hpp"

namespace coop::test {

inline float rand_float(std::mt19937_64& g, float lo = -1e3f, float hi = 1e3f) {
  return std::uniform_real_distribution<float>(lo, hi)(g);
}
template <std::size_t N>
void rand_floats(std::mt19937_64& g, float (&v)[N]) {
  for (auto& x : v) x = rand_float(g);
}
inline std::uint16_t rand_u16(std::mt19937_64& g) { return std::uint16_t(g() & 0xFFFFu); }

inline hal::fri::FriKrlData random_krl(std::mt19937_64& g) {
  hal::fri::FriKrlData k;
  rand_floats(g, k.real_data);
  for (auto& i : k.int_data) i = std::int32_t(std::uint32_t(g()));
  k.bool_data = rand_u16(g);
  k.fill = rand_u16(g);
  return k;
}

inline hal::fri::FriMeasurement random_measurement(std::mt19937_64& g) {
  using namespace hal::fri;
  FriMeasurement m;
  m.head.send_seq_count = rand_u16(g);
  m.head.refl_seq_count = rand_u16(g);
  m.head.packet_size = std::uint16_t(kMeasurementSize);
  m.head.datagram_id = kMeasurementId;
  m.krl = random_krl(g);
  m.intf.timestamp_s = rand_float(g, 0, 1e4f);
  m.intf.state = FriState(int(g() % 4) - 1);
  m.intf.quality = FriQuality(int(g() % 5) - 1);
  m.intf.desired_msr_sample_time_s = rand_float(g, 0, 1);
  m.intf.desired_cmd_sample_time_s = rand_float(g, 0, 1);
  m.intf.safety_limits = rand_float(g);
  m.intf.stat.answer_rate = rand_float(g, 0, 1);
  m.intf.stat.latency_s = rand_float(g, 0, 1);
  m.intf.stat.jitter_s = rand_float(g, 0, 1);
  m.intf.stat.miss_rate = rand_float(g, 0, 1);
  m.intf.stat.miss_counter = std::uint32_t(g());
  m.robot.power = rand_u16(g);
  m.robot.control = rand_u16(g);
  m.robot.error = rand_u16(g);
  m.robot.warning = rand_u16(g);
  rand_floats(g, m.robot.temperature);
  FriRobotData& d = m.data;
  rand_floats(g, d.msr_jnt_pos);
  rand_floats(g, d.msr_cart_pos);
  rand_floats(g, d.cmd_jnt_pos);
  rand_floats(g, d.cmd_jnt_pos_fri_offset);
  rand_floats(g, d.cmd_cart_pos);
  rand_floats(g, d.cmd_cart_pos_fri_offset);
  rand_floats(g, d.msr_jnt_trq);
  rand_floats(g, d.est_ext_jnt_trq);
  rand_floats(g, d.est_ext_tcp_ft);
  rand_floats(g, d.jacobian);
  rand_floats(g, d.mass_matrix);
  rand_floats(g, d.gravity);
  return m;
}

inline hal::fri::FriCommand random_command(std::mt19937_64& g) {
  using namespace hal::fri;
  FriCommand c;
  c.head.send_seq_count = rand_u16(g);
  c.head.refl_seq_count = rand_u16(g);
  c.head.packet_size = std::uint16_t(kCommandSize);
  c.head.datagram_id = kCommandId;
  c.krl = random_krl(g);
  c.cmd.cmd_flags = std::uint32_t(g()) & cmd_flags::kAll;
  rand_floats(g, c.cmd.jnt_pos);
  rand_floats(g, c.cmd.cart_pos);
  rand_floats(g, c.cmd.add_jnt_trq);
  rand_floats(g, c.cmd.add_tcp_ft);
  rand_floats(g, c.cmd.jnt_stiffness);
  rand_floats(g, c.cmd.jnt_damping);
  rand_floats(g, c.cmd.cart_stiffness);
  rand_floats(g, c.cmd.cart_damping);
  return c;
}

}  // namespace coop::test
