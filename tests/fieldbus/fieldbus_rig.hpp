// A test rig: the robot port over a transport (CANopen on socketpairs, EtherCAT-style on UDP loopback or
// AF_PACKET on lo) against the simulated drives in lock-step on simulated time (coop/tools/lockstep.hpp:
// no drive thread, deadlines and injected delays in simulated nanoseconds, so a run's verdict never
// depends on the machine's scheduling), and the in-process reference (SimRobotPort on the same plant
// type). Bounded everywhere: every loop has a cycle cap.
#pragma once

#include <cstdio>
#include <cmath>
#include <memory>

#include "coop/hal/can/posix/socket_carriers.hpp"
#include "coop/hal/ethercat/posix/socket_carriers.hpp"
#include "coop/hal/sim/model_plant.hpp"
#include "coop/hal/sim/sim_robot_port.hpp"
#include "coop/model/algorithms.hpp"
#include "coop/tools/cia402_drive_sim.hpp"
#include "coop/tools/lockstep.hpp"

namespace fieldbus_test {

using namespace coop;
using namespace coop::hal;

/// The scenario's control law: gravity compensation of the controller's model plus a joint PD to q_home
/// with a small elbow excursion (0.03 rad at 2 Hz); deterministic, same on both sides.
struct Law {
  BimanualModel model = make_default_bimanual_model();
  ArmData data[2];
  Vec14 q_home;
  Law() {
    q_home << model.q_home[0], model.q_home[1];
  }
  Vec14 operator()(const RobotState& s, std::size_t k) {
    Vec14 tau;
    const double t = double(k) * config::kControlPeriod_s;
    for (std::size_t a = 0; a < 2; ++a) {
      Vec7 g;
      (void)gravity_torques(model.arm[a], data[a], s.arm[a].q, g);
      Vec7 qref = q_home.segment<7>(Eigen::Index(7 * a));
      qref(3) += 0.03 * std::sin(2.0 * M_PI * 2.0 * t);
      tau.segment<7>(Eigen::Index(7 * a)) = g + 300.0 * (qref - s.arm[a].q) - 20.0 * s.arm[a].qd;
    }
    return tau;
  }
};

inline sim::SceneParams scene() { return sim::default_scene(); }

inline Vec14 home() {
  const BimanualModel m = make_default_bimanual_model();
  Vec14 q;
  q << m.q_home[0], m.q_home[1];
  return q;
}

/// Reference: the scenario in process. Returns q after each of `cycles` cycles. quantized: the state and
/// the command pass through the drives' units (increments, per-mille) as they do on a transport.
inline void run_reference(std::size_t cycles, Vec14* q_out, bool quantized = false) {
  static sim::ModelPlant plant;  // large: keep off the stack
  (void)plant.configure(scene());
  (void)plant.reset(home());
  sim::SimPortConfig pc;
  sim::SimRobotPort port(plant, pc);
  Law law;
  RobotState s;
  for (std::size_t k = 0; k < cycles; ++k) {
    (void)port.read(s);
    const cia402::Cia402PortConfig units = cia402::lwr4_config();
    if (quantized) {
      for (std::size_t i = 0; i < cia402::kDrives; ++i) {
        ArmMeasurement& m = s.arm[i / 7];
        const Eigen::Index j = Eigen::Index(i % 7);
        std::int32_t inc = 0;
        (void)cia402::position_increments(units.scaling[i], m.q(j), inc);
        m.q(j) = cia402::position_rad(units.scaling[i], inc);
        (void)cia402::velocity_increments(units.scaling[i], m.qd(j), inc);
        m.qd(j) = cia402::velocity_radps(units.scaling[i], inc);
      }
    }
    RobotCommand c;
    c.tau = law(s, k);
    if (quantized) {
      for (std::size_t i = 0; i < cia402::kDrives; ++i) {
        std::int16_t pm = 0;
        (void)cia402::torque_permille(units.scaling[i], c.tau(Eigen::Index(i)), pm);
        c.tau(Eigen::Index(i)) = cia402::torque_Nm(units.scaling[i], pm);
      }
    }
    (void)port.write(c);
    q_out[k] = plant.state().q;
  }
}

enum class Transport { kCanFd, kCanClassic, kEthercatUdp, kEthercatRaw };

/// Master + simulated drives for one transport, in lock-step on `clock`.
struct Rig {
  Transport transport;
  tools::SimulatedClock clock;
  std::unique_ptr<sim::ModelPlant> plant = std::make_unique<sim::ModelPlant>();
  cia402::Cia402PortConfig port_config = cia402::lwr4_config();
  tools::FaultPlan faults;
  // CAN
  std::unique_ptr<can::DatagramCanCarrier> master_bus[2], drive_bus[2];
  std::unique_ptr<tools::LockstepCan> can_lockstep;
  std::unique_ptr<can::CanopenLink> can_link;
  std::unique_ptr<tools::CanDriveSim> can_sim;
  // EtherCAT
  std::unique_ptr<ethercat::DatagramEthercatCarrier> master_udp, drive_udp;
  std::unique_ptr<ethercat::RawEthercatCarrier> master_raw, drive_raw;
  ethercat::EthercatCarrier* master_ecat = nullptr;
  ethercat::EthercatCarrier* drive_ecat = nullptr;
  std::unique_ptr<tools::LockstepEthercat> ecat_lockstep;
  std::unique_ptr<ethercat::EthercatLink> ecat_link;
  std::unique_ptr<tools::EthercatDriveSim> ecat_sim;

  std::unique_ptr<tools::SimDrives> drives;
  std::unique_ptr<cia402::Cia402RobotPort> port;
  sim::Plant* drives_plant = nullptr;  ///< the plant behind the drives (nullptr: `plant`)
  bool available = false;
  std::int64_t timeout_ns = 200'000'000;
  std::uint32_t max_bad = 10;

  explicit Rig(Transport t) : transport(t) {}

  /// Build everything; false if the transport is not available here (AF_PACKET not permitted).
  bool open(std::uint16_t udp_base = 0) {
    (void)plant->configure(scene());
    (void)plant->reset(home());
    drives = std::make_unique<tools::SimDrives>(drives_plant != nullptr ? *drives_plant : *plant, port_config.scaling,
                                                faults, &clock);
    port_config.pacer = &clock;  // each read() starts at the next 1 ms boundary of simulated time
    cia402::ProcessDataLink* link = nullptr;
    if (transport == Transport::kCanFd || transport == Transport::kCanClassic) {
      const bool fd = transport == Transport::kCanFd;
      for (int b = 0; b < 2; ++b) {
        int x = -1, y = -1;
        if (!ok(can::make_socketpair(x, y))) return false;
        master_bus[b] = std::make_unique<can::DatagramCanCarrier>(x);
        drive_bus[b] = std::make_unique<can::DatagramCanCarrier>(y);
      }
      can::CanCarrier* mb[2] = {master_bus[0].get(), master_bus[1].get()};
      can::CanCarrier* db[2] = {drive_bus[0].get(), drive_bus[1].get()};
      can_lockstep = std::make_unique<tools::LockstepCan>(mb, db, 2, clock);
      can::CanopenLinkConfig lc;
      lc.fd = fd;
      lc.clock = &clock;
      lc.receive_timeout_ns = timeout_ns;
      lc.heartbeat_timeout_cycles = 1000;
      can_link = std::make_unique<can::CanopenLink>(can_lockstep->masters(), lc);
      tools::CanSimConfig sc;
      sc.fd = fd;
      can_sim = std::make_unique<tools::CanDriveSim>(*drives, can_lockstep->drives(), sc);
      can_lockstep->attach(*can_sim);
      can_sim->power_on();
      link = can_link.get();
    } else {
      if (transport == Transport::kEthercatUdp) {
        int m = -1, d = -1;
        const std::uint16_t mp = std::uint16_t(udp_base), dp = ethercat::kUdpPort;
        if (!ok(ethercat::open_udp(dp, mp, d))) return false;
        if (!ok(ethercat::open_udp(mp, dp, m))) return false;
        master_udp = std::make_unique<ethercat::DatagramEthercatCarrier>(m);
        drive_udp = std::make_unique<ethercat::DatagramEthercatCarrier>(d);
        master_ecat = master_udp.get();
        drive_ecat = drive_udp.get();
      } else {
        master_raw = std::make_unique<ethercat::RawEthercatCarrier>();
        drive_raw = std::make_unique<ethercat::RawEthercatCarrier>();
        const ethercat::Mac master_mac{{0x02, 0, 0, 0, 0, 0x01}}, drive_mac{{0x02, 0, 0, 0, 0, 0x02}};
        if (!ok(master_raw->open("lo", drive_mac)) || !ok(drive_raw->open("lo", master_mac))) return false;
        master_ecat = master_raw.get();
        drive_ecat = drive_raw.get();
      }
      ethercat::EthercatLinkConfig lc;
      lc.clock = &clock;
      lc.receive_timeout_ns = timeout_ns;
      lc.max_bad_cycles = max_bad;
      ecat_lockstep = std::make_unique<tools::LockstepEthercat>(*master_ecat, *drive_ecat, clock);
      ecat_link = std::make_unique<ethercat::EthercatLink>(ecat_lockstep->master(), lc);
      ecat_sim = std::make_unique<tools::EthercatDriveSim>(*drives, ecat_lockstep->drive());
      ecat_lockstep->attach(*ecat_sim);
      drives->power_on();
      link = ecat_link.get();
    }
    port = std::make_unique<cia402::Cia402RobotPort>(*link, port_config);
    available = true;
    return ok(port->start());
  }

  /// Bring up (bounded); true when operational. Returns with the cycle of the first operational read open
  /// (its state in `s`): the caller writes next.
  bool bring_up() {
    RobotState s;
    return bring_up(s);
  }
  bool bring_up(RobotState& s) {
    for (int k = 0; k < 3000; ++k) {
      (void)port->read(s);
      if (port->phase() == cia402::PortPhase::kOperational) return true;
      if (port->phase() == cia402::PortPhase::kSafe) {
        std::printf("\n  bring-up failed: %s (drive %zu)\n", cia402::to_string(port->safe_reason()), port->safe_drive());
        return false;
      }
      (void)port->write(RobotCommand{});
    }
    return false;
  }

  /// Drive-cycles whose answers were not there in their cycle (CAN: missing inputs + late TPDOs;
  /// EtherCAT: bad cycles + late frames).
  [[nodiscard]] std::uint64_t off_time_frames() const {
    if (can_link) return can_link->stats().missing_inputs + can_link->stats().late_frames;
    return ecat_link->stats().bad_cycles + ecat_link->stats().late_frames;
  }
  /// Frames sent but not readable within the real-time transit bound (lockstep.hpp); must stay 0.
  [[nodiscard]] std::uint64_t lost_in_transit() const {
    return can_lockstep ? can_lockstep->stats().lost_in_transit : ecat_lockstep->stats().lost_in_transit;
  }
};

}  // namespace fieldbus_test
