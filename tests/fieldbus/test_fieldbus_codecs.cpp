// Frame codecs: SocketCAN wire frames, CANopen messages and the EtherCAT-style process-data frame round
// trip; malformed input is rejected with a status; the bus-load budget claims of docs/fieldbus.md.
#include <cstring>

#include "coop/hal/can/canopen.hpp"
#include "coop/hal/ethercat/ethercat.hpp"
#include "test_helpers.hpp"

using namespace coop;
using namespace coop::hal;
using namespace coop::hal::can;

TEST_GROUP(CanWire){};

TEST(CanWire, ClassicAndFdRoundTripWithTheSocketCanLayout) {
  CanFrame f;
  f.id = 0x185;
  f.len = 8;
  for (int i = 0; i < 8; ++i) f.data[i] = std::uint8_t(0xA0 + i);
  std::uint8_t b[kFdWireBytes];
  std::size_t n = 0;
  CHECK(ok(encode_wire(f, b, sizeof b, n)));
  CHECK_EQUAL(16u, n);
  CHECK_EQUAL(0x85, b[0]);  // can_id little-endian
  CHECK_EQUAL(0x01, b[1]);
  CHECK_EQUAL(8, b[4]);     // len
  CHECK_EQUAL(0xA0, b[8]);  // data at offset 8
  CanFrame g;
  CHECK(ok(decode_wire(b, n, g)));
  CHECK(g.id == f.id && g.len == f.len && !g.fd);
  MEMCMP_EQUAL(f.data, g.data, 8);

  f.fd = true;
  f.brs = true;
  f.len = 16;
  f.extended = true;
  f.id = 0x1ABCDEF;
  CHECK(ok(encode_wire(f, b, sizeof b, n)));
  CHECK_EQUAL(72u, n);
  CHECK_EQUAL(0x80, b[3] & 0x80);  // EFF flag
  CHECK_EQUAL(kFdBrs | kFdFdf, b[5]);
  CHECK(ok(decode_wire(b, n, g)));
  CHECK(g.fd && g.brs && g.extended && g.id == 0x1ABCDEF && g.len == 16);
}

TEST(CanWire, MalformedIsRejected) {
  std::uint8_t b[kFdWireBytes] = {};
  CanFrame g;
  g.id = 77;
  CHECK(decode_wire(b, 15, g) == Status::kBadSize);
  CHECK(decode_wire(b, 17, g) == Status::kBadSize);
  CHECK(decode_wire(b, 0, g) == Status::kBadSize);
  b[4] = 9;  // classic len > 8
  CHECK(decode_wire(b, 16, g) == Status::kInvalidArgument);
  b[4] = 13;  // not an FD length
  CHECK(decode_wire(b, 72, g) == Status::kInvalidArgument);
  b[4] = 0;
  b[3] = 0x20;  // error frame
  CHECK(decode_wire(b, 16, g) == Status::kInvalidArgument);
  b[3] = 0;
  b[1] = 0x08;  // 11-bit id 0x800
  CHECK(decode_wire(b, 16, g) == Status::kInvalidArgument);
  CHECK_EQUAL(77u, g.id);  // untouched
  CanFrame f;
  f.len = 9;
  std::size_t n = 0;
  CHECK(encode_wire(f, b, sizeof b, n) == Status::kInvalidArgument);
  f.len = 8;
  CHECK(encode_wire(f, b, 10, n) == Status::kCapacityExceeded);
  CHECK_EQUAL(16, fd_length_for(13));
  CHECK_EQUAL(8, fd_length_for(8));
  CHECK_EQUAL(64, fd_length_for(49));
}

TEST_GROUP(Canopen){};

TEST(Canopen, MessagesRoundTrip) {
  Message m;
  CHECK(ok(decode_message(make_nmt(nmt::kStart, 0), false, m)));
  CHECK(m.kind == MessageKind::kNmt && m.nmt_command == nmt::kStart && m.nmt_target == 0);
  CHECK(ok(decode_message(make_sync(17), false, m)));
  CHECK(m.kind == MessageKind::kSync && m.sync_counter == 17);
  CHECK(ok(decode_message(make_emcy(5, 0x2310, 1), false, m)));
  CHECK(m.kind == MessageKind::kEmcy && m.node == 5 && m.emcy_code == 0x2310 && m.emcy_register == 1);
  CHECK_EQUAL(0x085u, make_emcy(5, 1, 0).id);
  CHECK(ok(decode_message(make_heartbeat(7, nmt::kOperational), false, m)));
  CHECK(m.kind == MessageKind::kHeartbeat && m.node == 7 && m.heartbeat_state == 5);
  CHECK_EQUAL(0x707u, make_heartbeat(7, 5).id);
  const cia402::RxPdo rx{0x0F, -321, 10};
  for (bool fd : {false, true}) {
    const CanFrame r = make_rpdo(3, rx, fd, true);
    CHECK_EQUAL(0x203u, r.id);
    CHECK(ok(decode_message(r, fd, m)));
    CHECK(m.kind == MessageKind::kRpdo1 && m.rpdo.controlword == 0x0F && m.rpdo.target_torque == -321 && m.rpdo.mode == 10);
    const cia402::TxPdo tx{0x0237, -7654321, -999, 1234567, 10};
    CanFrame frames[2];
    const std::size_t n = make_tpdos(3, tx, 42, fd, true, frames);
    CHECK_EQUAL(fd ? 1u : 2u, n);
    cia402::TxPdo merged;
    for (std::size_t k = 0; k < n; ++k) {
      std::uint8_t wire[kFdWireBytes];
      std::size_t wn = 0;
      CanFrame back;
      CHECK(ok(encode_wire(frames[k], wire, sizeof wire, wn)));
      CHECK(ok(decode_wire(wire, wn, back)));
      CHECK(back.id == frames[k].id && back.len == frames[k].len && back.fd == fd);
      CHECK(ok(decode_message(frames[k], fd, m)));
      CHECK_EQUAL(42, m.sync_counter);
      CHECK_EQUAL(3, m.node);
      if (m.kind == MessageKind::kTpdo1) {
        merged.statusword = m.tpdo.statusword;
        merged.position = m.tpdo.position;
        merged.mode_display = m.tpdo.mode_display;
        if (fd) {
          merged.velocity = m.tpdo.velocity;
          merged.torque = m.tpdo.torque;
        }
        CHECK_EQUAL(0x183u, frames[k].id);
      } else {
        CHECK(m.kind == MessageKind::kTpdo2);
        CHECK_EQUAL(0x283u, frames[k].id);
        merged.velocity = m.tpdo.velocity;
        merged.torque = m.tpdo.torque;
      }
    }
    CHECK(merged.statusword == tx.statusword && merged.position == tx.position && merged.torque == tx.torque &&
          merged.velocity == tx.velocity && merged.mode_display == tx.mode_display);
  }
  CanFrame other;
  other.id = 0x581;  // SDO: outside our set
  other.len = 8;
  CHECK(ok(decode_message(other, false, m)));
  CHECK(m.kind == MessageKind::kOther);
}

TEST(Canopen, MalformedMessagesAreRejected) {
  Message m;
  m.node = 99;
  CanFrame f = make_nmt(1, 0);
  f.len = 1;
  CHECK(decode_message(f, false, m) == Status::kBadSize);
  f = make_sync(0);
  f.len = 2;
  CHECK(decode_message(f, false, m) == Status::kBadSize);
  CHECK(decode_message(make_sync(241), false, m) == Status::kInvalidArgument);
  f = make_emcy(4, 1, 0);
  f.len = 7;
  CHECK(decode_message(f, false, m) == Status::kBadSize);
  CHECK(decode_message(make_heartbeat(4, 0x33), false, m) == Status::kInvalidArgument);
  f = make_heartbeat(0, 5);  // node 0
  CHECK(decode_message(f, false, m) == Status::kInvalidArgument);
  CanFrame tp[2];
  (void)make_tpdos(2, cia402::TxPdo{}, 1, false, false, tp);
  tp[0].len = 7;
  CHECK(decode_message(tp[0], false, m) == Status::kBadSize);
  CHECK(decode_message(tp[1], true, m) == Status::kInvalidArgument);  // no TPDO2 in the FD mapping
  (void)make_tpdos(2, cia402::TxPdo{}, 1, true, true, tp);
  CHECK(decode_message(tp[0], false, m) == Status::kBadSize);  // FD frame where classic is mapped
  tp[0].len = 12;
  CHECK(decode_message(tp[0], true, m) == Status::kBadSize);
  f = make_rpdo(2, cia402::RxPdo{}, false, false);
  f.len = 4;
  CHECK(decode_message(f, false, m) == Status::kBadSize);
  f.rtr = true;
  CHECK(decode_message(f, false, m) == Status::kInvalidArgument);
  CHECK_EQUAL(99, m.node);  // untouched
}

TEST(Canopen, BusLoadBudget) {
  // A classic 8-byte frame at 1 Mbit/s is about 0.13 ms (the reference's figure), worst-case stuffing.
  const double t8 = frame_time_s(8, false, false, false, 1e6, 1e6);
  CHECK(t8 > 0.110e-3 && t8 < 0.140e-3);
  // Classic CAN at 1 Mbit/s: 7 drives per bus do not fit 1 kHz; 2 do, 3 do not.
  CHECK(cycle_bus_time_s(false, 7, 1e6, 1e6) > 1e-3);
  CHECK(cycle_bus_time_s(false, 2, 1e6, 1e6) < 1e-3);
  CHECK(cycle_bus_time_s(false, 3, 1e6, 1e6) > 1e-3);
  // CAN FD, 1 Mbit/s arbitration: 7 drives fit 1 kHz with a 5 or 8 Mbit/s data phase, not with 2.
  CHECK(cycle_bus_time_s(true, 7, 1e6, 5e6) < 1e-3);
  CHECK(cycle_bus_time_s(true, 7, 1e6, 8e6) < 0.8e-3);
  CHECK(cycle_bus_time_s(true, 7, 1e6, 2e6) > 1e-3);
  CHECK(cycle_bus_time_s(true, 7, 500e3, 2e6) > 1e-3);
}

TEST_GROUP(EthercatFrame){};

TEST(EthercatFrame, RoundTripWithBothHeaders) {
  ethercat::Frame f;
  f.index = 200;
  f.wkc = 42;
  for (std::size_t i = 0; i < cia402::kDrives; ++i) {
    f.out[i] = cia402::RxPdo{std::uint16_t(0x0F + i), std::int16_t(-100 * int(i)), 10};
    f.in[i] = cia402::TxPdo{std::uint16_t(0x237), std::int32_t(1000 * i) - 5000, std::int16_t(i), -std::int32_t(i * 77), 10};
  }
  for (bool eth : {true, false}) {
    std::uint8_t b[ethercat::kEthernetFrameBytes];
    std::size_t n = 0;
    CHECK(ok(ethercat::encode_frame(f, eth, b, sizeof b, n)));
    CHECK_EQUAL(eth ? ethercat::kEthernetFrameBytes : ethercat::kUdpPayloadBytes, n);
    if (eth) {
      CHECK_EQUAL(0x88, b[12]);
      CHECK_EQUAL(0xA4, b[13]);
    }
    const std::uint8_t* h = b + (eth ? 14 : 0);
    CHECK_EQUAL(1, h[1] >> 4);  // type 1
    CHECK_EQUAL(12, h[2]);      // LRW
    CHECK_EQUAL(200, h[3]);
    ethercat::Frame g;
    CHECK(ok(ethercat::decode_frame(b, n, eth, g)));
    CHECK_EQUAL(200, g.index);
    CHECK_EQUAL(42, g.wkc);
    for (std::size_t i = 0; i < cia402::kDrives; ++i) {
      CHECK(g.out[i].controlword == f.out[i].controlword && g.out[i].target_torque == f.out[i].target_torque);
      CHECK(g.in[i].position == f.in[i].position && g.in[i].velocity == f.in[i].velocity && g.in[i].torque == f.in[i].torque);
    }
  }
  CHECK_EQUAL(42, ethercat::kExpectedWkc);
}

TEST(EthercatFrame, MalformedIsRejected) {
  ethercat::Frame f;
  std::uint8_t b[ethercat::kEthernetFrameBytes + 8];
  std::size_t n = 0;
  CHECK(ok(ethercat::encode_frame(f, true, b, sizeof b, n)));
  ethercat::Frame g;
  g.index = 9;
  CHECK(ethercat::decode_frame(b, n - 1, true, g) == Status::kBadSize);
  CHECK(ethercat::decode_frame(b + 14, n - 14 + 1, false, g) == Status::kBadSize);
  CHECK(ethercat::decode_frame(nullptr, 0, false, g) == Status::kInvalidArgument);
  auto flip = [&](std::size_t at, std::uint8_t v) {
    std::uint8_t c[sizeof b];
    std::memcpy(c, b, n);
    c[at] = v;
    return ethercat::decode_frame(c, n, true, g);
  };
  CHECK(flip(13, 0xA5) == Status::kInvalidArgument);  // EtherType
  CHECK(flip(15, 0x20) == Status::kInvalidArgument);  // EtherCAT type 2
  CHECK(flip(14, 0x00) == Status::kBadSize);          // header length
  CHECK(flip(16, 7) == Status::kInvalidArgument);     // command BWR
  CHECK(flip(18, 1) == Status::kInvalidArgument);     // address
  CHECK(flip(22, 0x00) == Status::kBadSize);          // datagram length
  CHECK(flip(23, 0x80) == Status::kInvalidArgument);  // more follows
  CHECK_EQUAL(9, g.index);                            // untouched
  // Any single-byte change of the headers either decodes or is rejected: never anything else.
  for (std::size_t at = 0; at < 26; ++at) {
    for (int v = 0; v < 256; v += 17) {
      const Status s = flip(at, std::uint8_t(v));
      CHECK(ok(s) || s == Status::kBadSize || s == Status::kInvalidArgument);
    }
  }
  CHECK(ethercat::encode_frame(f, true, b, 100, n) == Status::kCapacityExceeded);
}
