// Fieldbus HAL: per-cycle codec work of the master for 14 drives on each transport, and the
// loopback round trip of one whole port cycle against the simulated drives in a server thread.
//   fieldbus/<transport>/encode_decode_cycle   master side: encode the outputs (SYNC + 14 RPDOs / the LRW
//                                              frame) to wire bytes and decode the inputs (TPDOs / the
//                                              returned frame) from wire bytes
//   fieldbus/<transport>/loopback_cycle        port.read() + port.write() over socketpairs (CAN) or UDP on
//                                              127.0.0.1 (EtherCAT), real time; unpaced (back to back)
// The 60 s at 1 kHz latency distribution (median, p99, max) is a separate run:
//   coop-cia402-drive-sim --latency can-fd|can-classic|ethercat-udp --seconds 60   (docs/fieldbus.md)
#include <benchmark/benchmark.h>

#include <atomic>
#include <memory>
#include <thread>

#include "coop/hal/can/posix/socket_carriers.hpp"
#include "coop/hal/cia402/posix/monotonic_clock.hpp"
#include "coop/hal/ethercat/posix/socket_carriers.hpp"
#include "coop/hal/sim/model_plant.hpp"
#include "coop/tools/cia402_drive_sim.hpp"

namespace {

using namespace coop;
using namespace coop::hal;

cia402::ProcessImage sample_image() {
  cia402::ProcessImage img;
  for (std::size_t i = 0; i < cia402::kDrives; ++i) {
    img.out[i] = cia402::RxPdo{0x0F, std::int16_t(10 * i), 10};
    img.in[i] = cia402::TxPdo{0x0237, std::int32_t(12345 * i), std::int16_t(i), std::int32_t(-77 * i), 10};
  }
  return img;
}

void can_encode_decode(benchmark::State& state, bool fd) {
  const cia402::ProcessImage img = sample_image();
  // The inputs as they arrive: wire bytes of each drive's TPDO(s).
  std::uint8_t in_wire[cia402::kDrives][2][can::kFdWireBytes];
  std::size_t in_size[cia402::kDrives][2] = {};
  std::size_t in_count[cia402::kDrives] = {};
  for (std::size_t i = 0; i < cia402::kDrives; ++i) {
    can::CanFrame frames[2];
    in_count[i] = can::make_tpdos(std::uint8_t(1 + i % 7), img.in[i], 5, fd, true, frames);
    for (std::size_t k = 0; k < in_count[i]; ++k)
      (void)can::encode_wire(frames[k], in_wire[i][k], can::kFdWireBytes, in_size[i][k]);
  }
  std::uint8_t out_wire[can::kFdWireBytes];
  for (auto _ : state) {
    std::size_t n = 0;
    (void)can::encode_wire(can::make_sync(5), out_wire, sizeof out_wire, n);
    benchmark::DoNotOptimize(out_wire);
    for (std::size_t i = 0; i < cia402::kDrives; ++i) {
      (void)can::encode_wire(can::make_rpdo(std::uint8_t(1 + i % 7), img.out[i], fd, true), out_wire, sizeof out_wire, n);
      benchmark::DoNotOptimize(out_wire);
    }
    for (std::size_t i = 0; i < cia402::kDrives; ++i) {
      for (std::size_t k = 0; k < in_count[i]; ++k) {
        can::CanFrame f;
        can::Message m;
        (void)can::decode_wire(in_wire[i][k], in_size[i][k], f);
        (void)can::decode_message(f, fd, m);
        benchmark::DoNotOptimize(m);
      }
    }
  }
}

void ethercat_encode_decode(benchmark::State& state) {
  const cia402::ProcessImage img = sample_image();
  ethercat::Frame f;
  for (std::size_t i = 0; i < cia402::kDrives; ++i) {
    f.out[i] = img.out[i];
    f.in[i] = img.in[i];
  }
  f.wkc = ethercat::kExpectedWkc;
  std::uint8_t reply[ethercat::kUdpPayloadBytes];
  std::size_t rn = 0;
  (void)ethercat::encode_frame(f, false, reply, sizeof reply, rn);
  std::uint8_t out[ethercat::kUdpPayloadBytes];
  for (auto _ : state) {
    std::size_t n = 0;
    (void)ethercat::encode_frame(f, false, out, sizeof out, n);
    benchmark::DoNotOptimize(out);
    ethercat::Frame g;
    (void)ethercat::decode_frame(reply, rn, false, g);
    benchmark::DoNotOptimize(g);
  }
}

/// Port + link + simulated drives in a thread, over the loopback.
struct Loopback {
  cia402::PosixMonotonicClock clock;
  std::unique_ptr<sim::ModelPlant> plant = std::make_unique<sim::ModelPlant>();
  cia402::Cia402PortConfig pc = cia402::lwr4_config();
  tools::FaultPlan faults;
  std::unique_ptr<tools::SimDrives> drives;
  std::unique_ptr<can::DatagramCanCarrier> mb[2], db[2];
  std::unique_ptr<can::CanopenLink> can_link;
  std::unique_ptr<tools::CanDriveSim> can_sim;
  std::unique_ptr<ethercat::DatagramEthercatCarrier> me, de;
  std::unique_ptr<ethercat::EthercatLink> ecat_link;
  std::unique_ptr<tools::EthercatDriveSim> ecat_sim;
  std::unique_ptr<cia402::Cia402RobotPort> port;
  std::atomic<bool> stop{false};
  std::thread server;

  bool open(int transport) {  // 0 CAN FD, 1 classic CAN, 2 EtherCAT/UDP
    (void)plant->configure(sim::default_scene());
    const BimanualModel m = make_default_bimanual_model();
    Vec14 q;
    q << m.q_home[0], m.q_home[1];
    (void)plant->reset(q);
    pc.max_missed_inputs = 1u << 30;
    drives = std::make_unique<tools::SimDrives>(*plant, pc.scaling, faults);
    cia402::ProcessDataLink* link = nullptr;
    if (transport < 2) {
      for (int b = 0; b < 2; ++b) {
        int x = -1, y = -1;
        if (!ok(can::make_socketpair(x, y))) return false;
        mb[b] = std::make_unique<can::DatagramCanCarrier>(x);
        db[b] = std::make_unique<can::DatagramCanCarrier>(y);
      }
      can::CanCarrier* mc[2] = {mb[0].get(), mb[1].get()};
      can::CanCarrier* dc[2] = {db[0].get(), db[1].get()};
      can::CanopenLinkConfig lc;
      lc.fd = transport == 0;
      lc.clock = &clock;
      lc.receive_timeout_ns = 50'000'000;
      can_link = std::make_unique<can::CanopenLink>(mc, lc);
      tools::CanSimConfig sc;
      sc.fd = lc.fd;
      can_sim = std::make_unique<tools::CanDriveSim>(*drives, dc, sc);
      can_sim->power_on();
      link = can_link.get();
    } else {
      int x = -1, y = -1;
      if (!ok(ethercat::open_udp(ethercat::kUdpPort, 34999, y)) || !ok(ethercat::open_udp(34999, ethercat::kUdpPort, x)))
        return false;
      me = std::make_unique<ethercat::DatagramEthercatCarrier>(x);
      de = std::make_unique<ethercat::DatagramEthercatCarrier>(y);
      ethercat::EthercatLinkConfig lc;
      lc.clock = &clock;
      lc.receive_timeout_ns = 50'000'000;
      lc.max_bad_cycles = 1u << 30;
      ecat_link = std::make_unique<ethercat::EthercatLink>(*me, lc);
      ecat_sim = std::make_unique<tools::EthercatDriveSim>(*drives, *de);
      drives->power_on();
      link = ecat_link.get();
    }
    port = std::make_unique<cia402::Cia402RobotPort>(*link, pc);
    server = std::thread([this] {
      for (long k = 0; k < 100'000'000 && !stop; ++k) {
        const Status s = can_sim ? can_sim->poll(2'000'000) : ecat_sim->poll(2'000'000);
        if (s == Status::kWrongState) break;
      }
    });
    if (!ok(port->start())) return false;
    RobotState s;
    for (int k = 0; k < 3000 && port->phase() != cia402::PortPhase::kOperational; ++k) {
      (void)port->read(s);
      (void)port->write(RobotCommand{});
    }
    return port->phase() == cia402::PortPhase::kOperational;
  }
  ~Loopback() {
    stop = true;
    if (server.joinable()) server.join();
  }
};

void loopback_cycle(benchmark::State& state, int transport) {
  Loopback lb;
  if (!lb.open(transport)) {
    state.SkipWithError("loopback rig did not come up");
    return;
  }
  RobotState s;
  RobotCommand c;
  for (auto _ : state) {
    (void)lb.port->read(s);
    (void)lb.port->write(c);
  }
  state.counters["commanding"] = s.commanding() ? 1 : 0;
}

}  // namespace

BENCHMARK_CAPTURE(can_encode_decode, fd, true)->Name("fieldbus/can_fd/encode_decode_cycle");
BENCHMARK_CAPTURE(can_encode_decode, classic, false)->Name("fieldbus/can_classic/encode_decode_cycle");
BENCHMARK(ethercat_encode_decode)->Name("fieldbus/ethercat/encode_decode_cycle");
BENCHMARK_CAPTURE(loopback_cycle, can_fd, 0)->Name("fieldbus/can_fd/loopback_cycle")->UseRealTime()->Iterations(2000);
BENCHMARK_CAPTURE(loopback_cycle, can_classic, 1)->Name("fieldbus/can_classic/loopback_cycle")->UseRealTime()->Iterations(2000);
BENCHMARK_CAPTURE(loopback_cycle, ethercat_udp, 2)->Name("fieldbus/ethercat_udp/loopback_cycle")->UseRealTime()->Iterations(2000);
