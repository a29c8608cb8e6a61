// FRI codec: round trips of random valid datagrams, the byte layout against hand-computed offsets, and
// every class of malformed datagram rejected with its own status (fri_codec.hpp).
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "coop/hal/fri/fri_codec.hpp"
#include "coop/hal/fri/fri_supervisor.hpp"
#include "fri_test_data.hpp"

using namespace coop;
using namespace coop::hal::fri;

namespace {

// Independent little-endian readers for the layout checks (not the codec's own).
std::uint16_t le16(const std::uint8_t* b, std::size_t at) { return std::uint16_t(b[at] | (b[at + 1] << 8)); }
std::uint32_t le32(const std::uint8_t* b, std::size_t at) {
  return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 |
         std::uint32_t(b[at + 3]) << 24;
}
float lef(const std::uint8_t* b, std::size_t at) {
  const std::uint32_t u = le32(b, at);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
void put_le32(std::uint8_t* b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
}
void put_lef(std::uint8_t* b, std::size_t at, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  put_le32(b, at, u);
}

template <std::size_t N>
bool same(const float (&a)[N], const float (&b)[N]) {
  return std::memcmp(a, b, sizeof a) == 0;
}

bool equal(const FriMeasurement& a, const FriMeasurement& b) {
  bool eq = a.head.send_seq_count == b.head.send_seq_count && a.head.refl_seq_count == b.head.refl_seq_count &&
            a.head.packet_size == b.head.packet_size && a.head.datagram_id == b.head.datagram_id;
  eq = eq && same(a.krl.real_data, b.krl.real_data) &&
       std::memcmp(a.krl.int_data, b.krl.int_data, sizeof a.krl.int_data) == 0 &&
       a.krl.bool_data == b.krl.bool_data && a.krl.fill == b.krl.fill;
  const auto& s = a.intf;
  const auto& t = b.intf;
  eq = eq && s.timestamp_s == t.timestamp_s && s.state == t.state && s.quality == t.quality &&
       s.desired_msr_sample_time_s == t.desired_msr_sample_time_s &&
       s.desired_cmd_sample_time_s == t.desired_cmd_sample_time_s && s.safety_limits == t.safety_limits &&
       s.stat.answer_rate == t.stat.answer_rate && s.stat.latency_s == t.stat.latency_s &&
       s.stat.jitter_s == t.stat.jitter_s && s.stat.miss_rate == t.stat.miss_rate &&
       s.stat.miss_counter == t.stat.miss_counter;
  eq = eq && a.robot.power == b.robot.power && a.robot.control == b.robot.control &&
       a.robot.error == b.robot.error && a.robot.warning == b.robot.warning &&
       same(a.robot.temperature, b.robot.temperature);
  const auto& d = a.data;
  const auto& e = b.data;
  return eq && same(d.msr_jnt_pos, e.msr_jnt_pos) && same(d.msr_cart_pos, e.msr_cart_pos) &&
         same(d.cmd_jnt_pos, e.cmd_jnt_pos) && same(d.cmd_jnt_pos_fri_offset, e.cmd_jnt_pos_fri_offset) &&
         same(d.cmd_cart_pos, e.cmd_cart_pos) && same(d.cmd_cart_pos_fri_offset, e.cmd_cart_pos_fri_offset) &&
         same(d.msr_jnt_trq, e.msr_jnt_trq) && same(d.est_ext_jnt_trq, e.est_ext_jnt_trq) &&
         same(d.est_ext_tcp_ft, e.est_ext_tcp_ft) && same(d.jacobian, e.jacobian) &&
         same(d.mass_matrix, e.mass_matrix) && same(d.gravity, e.gravity);
}

bool equal(const FriCommand& a, const FriCommand& b) {
  const auto& c = a.cmd;
  const auto& d = b.cmd;
  return a.head.send_seq_count == b.head.send_seq_count && a.head.refl_seq_count == b.head.refl_seq_count &&
         a.head.packet_size == b.head.packet_size && a.head.datagram_id == b.head.datagram_id &&
         same(a.krl.real_data, b.krl.real_data) &&
         std::memcmp(a.krl.int_data, b.krl.int_data, sizeof a.krl.int_data) == 0 &&
         a.krl.bool_data == b.krl.bool_data && c.cmd_flags == d.cmd_flags && same(c.jnt_pos, d.jnt_pos) &&
         same(c.cart_pos, d.cart_pos) && same(c.add_jnt_trq, d.add_jnt_trq) && same(c.add_tcp_ft, d.add_tcp_ft) &&
         same(c.jnt_stiffness, d.jnt_stiffness) && same(c.jnt_damping, d.jnt_damping) &&
         same(c.cart_stiffness, d.cart_stiffness) && same(c.cart_damping, d.cart_damping);
}

struct Bytes {
  std::uint8_t b[1024] = {};
  std::size_t n = 0;
};

Bytes encoded(const FriMeasurement& m) {
  Bytes out;
  CHECK(ok(encode_measurement(m, out.b, sizeof out.b, out.n)));
  CHECK_EQUAL(kMeasurementSize, out.n);
  return out;
}
Bytes encoded(const FriCommand& c) {
  Bytes out;
  CHECK(ok(encode_command(c, out.b, sizeof out.b, out.n)));
  CHECK_EQUAL(kCommandSize, out.n);
  return out;
}

}  // namespace

TEST_GROUP(FriCodec) { std::mt19937_64 rng{20240917}; };

TEST(FriCodec, MeasurementRoundTripOfRandomDatagrams) {
  for (int k = 0; k < 500; ++k) {
    const FriMeasurement m = coop::test::random_measurement(rng);
    const Bytes w = encoded(m);
    FriMeasurement back;
    CHECK(ok(decode_measurement(w.b, w.n, back)));
    CHECK(equal(m, back));
    // and bytes -> value -> bytes is the identity
    const Bytes w2 = encoded(back);
    MEMCMP_EQUAL(w.b, w2.b, kMeasurementSize);
  }
}

TEST(FriCodec, CommandRoundTripOfRandomDatagrams) {
  for (int k = 0; k < 500; ++k) {
    const FriCommand c = coop::test::random_command(rng);
    const Bytes w = encoded(c);
    FriCommand back;
    CHECK(ok(decode_command(w.b, w.n, back)));
    CHECK(equal(c, back));
    const Bytes w2 = encoded(back);
    MEMCMP_EQUAL(w.b, w2.b, kCommandSize);
  }
}

TEST(FriCodec, MeasurementLayoutAtHandComputedOffsets) {
  FriMeasurement m = coop::test::random_measurement(rng);
  m.head.send_seq_count = 0xBEEF;
  m.head.refl_seq_count = 0x1234;
  m.intf.state = FriState::kCommand;
  m.intf.quality = FriQuality::kInvalid;
  m.krl.int_data[15] = -2;
  m.intf.stat.miss_counter = 0xA1B2C3D4u;
  m.data.msr_jnt_pos[0] = 0.25f;
  m.data.msr_jnt_pos[6] = -1.5f;
  m.data.jacobian[41] = 7.0f;
  m.data.gravity[6] = -3.75f;
  const Bytes w = encoded(m);
  const std::uint8_t* b = w.b;
  // header: 4 x u16
  CHECK_EQUAL(0xEF, b[0]);  // little-endian: low byte first
  CHECK_EQUAL(0xBE, b[1]);
  CHECK_EQUAL(0x1234, le16(b, 2));
  CHECK_EQUAL(916, le16(b, 4));
  CHECK_EQUAL(0x2006, le16(b, 6));
  // KRL: realData[16] at 8, intData[16] at 8 + 64 = 72, boolData at 72 + 64 = 136, fill at 138
  CHECK(lef(b, 8) == m.krl.real_data[0]);
  CHECK(lef(b, 8 + 4 * 15) == m.krl.real_data[15]);
  CHECK_EQUAL(0xFFFFFFFEu, le32(b, 72 + 4 * 15));
  CHECK_EQUAL(m.krl.bool_data, le16(b, 136));
  // interface state at 140: timestamp, state u16 at 144, quality u16 at 146, sample times 148 and 152,
  // safetyLimits 156, statistics: answerRate 160, latency 164, jitter 168, missRate 172, missCounter 176
  CHECK(lef(b, 140) == m.intf.timestamp_s);
  CHECK_EQUAL(2, le16(b, 144));
  CHECK_EQUAL(0xFFFF, le16(b, 146));
  CHECK(lef(b, 148) == m.intf.desired_msr_sample_time_s);
  CHECK(lef(b, 164) == m.intf.stat.latency_s);
  CHECK_EQUAL(0xA1B2C3D4u, le32(b, 176));
  CHECK_EQUAL(0xD4, b[176]);
  // robot state at 180: power, control, error, warning (u16), temperature[7] from 188 to 216
  CHECK_EQUAL(m.robot.power, le16(b, 180));
  CHECK_EQUAL(m.robot.warning, le16(b, 186));
  CHECK(lef(b, 188 + 4 * 6) == m.robot.temperature[6]);
  // robot data at 216: msrJntPos[7] 216, msrCartPos[12] 244, cmdJntPos[7] 292, cmdJntPosFriOffset 320,
  // cmdCartPos 348, cmdCartPosFriOffset 396, msrJntTrq 444, estExtJntTrq 472, estExtTcpFT[6] 500,
  // jacobian[42] 524, massMatrix[49] 692, gravity[7] 888 .. 916
  CHECK(lef(b, 216) == 0.25f);
  CHECK(lef(b, 216 + 24) == -1.5f);
  CHECK_EQUAL(0x3E800000u, le32(b, 216));  // 0.25f bit pattern
  CHECK(lef(b, 244) == m.data.msr_cart_pos[0]);
  CHECK(lef(b, 292) == m.data.cmd_jnt_pos[0]);
  CHECK(lef(b, 444) == m.data.msr_jnt_trq[0]);
  CHECK(lef(b, 500 + 20) == m.data.est_ext_tcp_ft[5]);
  CHECK(lef(b, 524 + 4 * 41) == 7.0f);
  CHECK(lef(b, 692) == m.data.mass_matrix[0]);
  CHECK(lef(b, 888 + 24) == -3.75f);
  CHECK_EQUAL(offset::kGravity, std::size_t(888));
}

TEST(FriCodec, CommandLayoutAtHandComputedOffsets) {
  FriCommand c = coop::test::random_command(rng);
  c.head.send_seq_count = 65535;
  c.cmd.cmd_flags = cmd_flags::kJntPos | cmd_flags::kJntTrq | cmd_flags::kJntStiff | cmd_flags::kJntDamp;
  c.cmd.jnt_pos[3] = 1.0f;
  c.cmd.add_jnt_trq[0] = -12.5f;
  c.cmd.jnt_stiffness[6] = 0.0f;
  c.cmd.cart_damping[5] = 0.7f;
  const Bytes w = encoded(c);
  const std::uint8_t* b = w.b;
  CHECK_EQUAL(65535, le16(b, 0));
  CHECK_EQUAL(376, le16(b, 4));
  CHECK_EQUAL(0x1005, le16(b, 6));
  // command at 140: cmdFlags u32, jntPos[7] 144, cartPos[12] 172, addJntTrq[7] 220, addTcpFT[6] 248,
  // jntStiffness[7] 272, jntDamping[7] 300, cartStiffness[6] 328, cartDamping[6] 352 .. 376
  CHECK_EQUAL(0x35u, le32(b, 140));
  CHECK(lef(b, 144 + 12) == 1.0f);
  CHECK(lef(b, 172) == c.cmd.cart_pos[0]);
  CHECK(lef(b, 220) == -12.5f);
  CHECK(lef(b, 248) == c.cmd.add_tcp_ft[0]);
  CHECK(lef(b, 272 + 24) == 0.0f);
  CHECK(lef(b, 300) == c.cmd.jnt_damping[0]);
  CHECK(lef(b, 328) == c.cmd.cart_stiffness[0]);
  CHECK(lef(b, 352 + 20) == 0.7f);
}

TEST(FriCodec, EveryMalformedMeasurementClassHasItsStatus) {
  const FriMeasurement m0 = coop::test::random_measurement(rng);
  const Bytes good = encoded(m0);
  FriMeasurement out = coop::test::random_measurement(rng);
  const FriMeasurement before = out;
  auto decode = [&](const Bytes& w) { return decode_measurement(w.b, w.n, out); };

  Bytes w = good;
  w.n = 5;  // no complete header
  CHECK(decode(w) == Status::kTruncated);
  CHECK(decode_measurement(nullptr, 916, out) == Status::kTruncated);
  for (std::size_t n : {std::size_t(8), std::size_t(100), std::size_t(915)}) {
    w = good;
    w.n = n;
    CHECK(decode(w) == Status::kTruncated);
  }
  w = good;
  w.n = 917;
  CHECK(decode(w) == Status::kBadSize);
  w = good;
  w.b[6] = 0x05;
  w.b[7] = 0x10;  // a command's id
  CHECK(decode(w) == Status::kBadId);
  w = good;
  w.b[4] = 0x95;  // packetSize 917
  CHECK(decode(w) == Status::kBadLength);
  // a non-finite value in every float region: KRL real, timestamp, stats, temperature, each data array
  const std::size_t float_offsets[] = {8, 8 + 60, 140, 148, 172, 188, 216, 244, 292, 320, 348, 396, 444,
                                       472, 500, 524, 692, 888, 912};
  for (std::size_t at : float_offsets) {
    w = good;
    put_lef(w.b, at, std::numeric_limits<float>::quiet_NaN());
    CHECK(decode(w) == Status::kNonFinite);
    put_lef(w.b, at, -std::numeric_limits<float>::infinity());
    CHECK(decode(w) == Status::kNonFinite);
  }
  // the integer fields may hold any bit pattern (intData, missCounter): still valid
  w = good;
  put_le32(w.b, 176, 0x7F800000u);
  put_le32(w.b, 72, 0x7FC00000u);
  CHECK(ok(decode_measurement(w.b, w.n, out)));
  out = before;
  // state and quality outside their enums
  for (std::uint16_t v : {std::uint16_t(3), std::uint16_t(7), std::uint16_t(0xFFFE), std::uint16_t(0x8000)}) {
    w = good;
    w.b[144] = std::uint8_t(v & 0xFF);
    w.b[145] = std::uint8_t(v >> 8);
    CHECK(decode(w) == Status::kOutOfRange);
  }
  for (std::uint16_t v : {std::uint16_t(4), std::uint16_t(0xFFFE)}) {
    w = good;
    w.b[146] = std::uint8_t(v & 0xFF);
    w.b[147] = std::uint8_t(v >> 8);
    CHECK(decode(w) == Status::kOutOfRange);
  }
  // nothing was written by any rejected decode
  CHECK(equal(before, out));
}

TEST(FriCodec, EveryMalformedCommandClassHasItsStatus) {
  const Bytes good = encoded(coop::test::random_command(rng));
  FriCommand out;
  auto decode = [&](const Bytes& w) { return decode_command(w.b, w.n, out); };
  Bytes w = good;
  w.n = 7;
  CHECK(decode(w) == Status::kTruncated);
  w.n = 375;
  CHECK(decode(w) == Status::kTruncated);
  w.n = 400;
  CHECK(decode(w) == Status::kBadSize);
  w = good;
  w.b[6] = 0x06;
  w.b[7] = 0x20;
  CHECK(decode(w) == Status::kBadId);
  w = good;
  w.b[4] = 0;
  CHECK(decode(w) == Status::kBadLength);
  for (std::size_t at : {std::size_t(8), std::size_t(144), std::size_t(220), std::size_t(372)}) {
    w = good;
    put_lef(w.b, at, std::numeric_limits<float>::infinity());
    CHECK(decode(w) == Status::kNonFinite);
  }
  w = good;
  put_le32(w.b, 140, 0x0002);  // velocity bit: not supported
  CHECK(decode(w) == Status::kOutOfRange);
}

TEST(FriCodec, EncodersRefuseWhatTheDecoderWouldReject) {
  FriMeasurement m = coop::test::random_measurement(rng);
  std::uint8_t buf[1024];
  std::size_t n = 1;
  CHECK(encode_measurement(m, buf, 915, n) == Status::kCapacityExceeded);
  CHECK_EQUAL(0u, n);
  m.data.gravity[3] = std::numeric_limits<float>::quiet_NaN();
  CHECK(encode_measurement(m, buf, sizeof buf, n) == Status::kNonFinite);
  m = coop::test::random_measurement(rng);
  m.intf.quality = FriQuality(5);
  CHECK(encode_measurement(m, buf, sizeof buf, n) == Status::kOutOfRange);
  FriCommand c = coop::test::random_command(rng);
  c.cmd.add_jnt_trq[2] = std::numeric_limits<float>::infinity();
  CHECK(encode_command(c, buf, sizeof buf, n) == Status::kNonFinite);
  c = coop::test::random_command(rng);
  c.cmd.cmd_flags = 0x0008;
  CHECK(encode_command(c, buf, sizeof buf, n) == Status::kOutOfRange);
  CHECK(encode_command(c, buf, 375, n) == Status::kCapacityExceeded);
  // packetSize and id are the codec's, whatever the struct says
  c = coop::test::random_command(rng);
  c.head.packet_size = 1;
  c.head.datagram_id = 2;
  CHECK(ok(encode_command(c, buf, sizeof buf, n)));
  CHECK_EQUAL(376, le16(buf, 4));
  CHECK_EQUAL(0x1005, le16(buf, 6));
}

TEST(FriCodec, SequenceDeltaWrapsAround) {
  CHECK_EQUAL(1, sequence_delta(65535, 0));
  CHECK_EQUAL(-1, sequence_delta(0, 65535));
  CHECK_EQUAL(10, sequence_delta(65530, 4));
  CHECK_EQUAL(0, sequence_delta(7, 7));
  CHECK_EQUAL(-32768, sequence_delta(0, 32768));
  CHECK_EQUAL(32767, sequence_delta(0, 32767));
}

TEST(FriCodec, SequenceTrackerLostDuplicateReorderedAcrossTheWrap) {
  SequenceTracker t;
  t.configure(64, 4);
  CHECK(t.classify(65533) == SequenceVerdict::kFirst);
  CHECK(t.classify(65534) == SequenceVerdict::kNext);
  CHECK_EQUAL(1, t.last_step());
  CHECK(t.classify(65534) == SequenceVerdict::kDuplicate);
  CHECK(t.classify(1) == SequenceVerdict::kNext);  // 65535 and 0 lost
  CHECK_EQUAL(3, t.last_step());
  CHECK(t.classify(0) == SequenceVerdict::kReordered);
  CHECK(t.classify(65535) == SequenceVerdict::kReordered);
  CHECK(t.classify(2) == SequenceVerdict::kNext);
  CHECK(t.classify(2 + 65) == SequenceVerdict::kJump);
  CHECK_EQUAL(2, t.last());
  // a persistent new counter (restarted KRC): followed after resync_after datagrams in order
  CHECK(t.classify(20000) == SequenceVerdict::kJump);
  CHECK(t.classify(20001) == SequenceVerdict::kJump);
  CHECK(t.classify(20002) == SequenceVerdict::kJump);
  CHECK(t.classify(20003) == SequenceVerdict::kFirst);
  CHECK(t.classify(20004) == SequenceVerdict::kNext);
}
