// End to end over each transport against the simulated drives, in lock-step on simulated time
// (coop/tools/lockstep.hpp): the scenario ends where the in-process simulation ends (tolerance below),
// faults reach the safe state in exactly the configured cycles, no drive ever receives a torque beyond its
// joint's limit, and neither a stalled host nor the machine's load changes any of it.
#include "fieldbus_rig.hpp"
#include "test_helpers.hpp"

#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

using namespace fieldbus_test;

namespace {

constexpr std::size_t kScenarioCycles = 300;

/// Documented tolerance (docs/fieldbus.md, "End-to-end tolerance"). Against the plain in-process run: the
/// transports quantize the command to 1 per-mille of the rated torque (rounding error <= 0.088 Nm on
/// joints 1-2), which the scenario's PD (300 Nm/rad) turns into a position offset of <= 0.088 / 300 =
/// 2.9e-4 rad; the tolerance is 5e-4 rad. Against the in-process run with the same quantization (state in
/// increments, command in per-mille) the transport must add nothing: the only difference left is that the
/// transport's q is itself in increments (half an increment, 3.0e-6 rad), plus 1e-9 rad.
constexpr double kToleranceRad = 5e-4;
const double kQuantizedToleranceRad = 0.5 / cia402::JointScaling{}.increments_per_rad + 1e-9;

/// Sleep in real time (a stalled host: preempted, page faults, a loaded sanitizer build beside it).
void stall_real_time(long ns) {
  timespec ts{0, ns};
  while (nanosleep(&ts, &ts) != 0) {
  }
}

/// The drives' plant, stalled in real time in one step: the drives answer 30 ms of wall time late, inside
/// the master's receive window (10 ms): a thread-served drive would have missed its deadline.
class StallingPlant final : public sim::Plant {
 public:
  StallingPlant(sim::Plant& inner, std::uint64_t stall_step) : inner_(inner), stall_step_(stall_step) {}
  Status reset(const Vec14& q) noexcept override { return inner_.reset(q); }
  Status set_plate_force(const sim::PlateForce& f) noexcept override { return inner_.set_plate_force(f); }
  Status step(const Vec14& tau) noexcept override {
    if (steps_++ == stall_step_) stall_real_time(30'000'000);
    return inner_.step(tau);
  }
  const sim::PlantState& state() const noexcept override { return inner_.state(); }
  const char* name() const noexcept override { return "stalling"; }

 private:
  sim::Plant& inner_;
  std::uint64_t stall_step_;
  std::uint64_t steps_ = 0;
};

double run_scenario(Rig& rig, const Vec14* reference, const Vec14* quantized, double& worst_quantized,
                    Vec14* trajectory = nullptr) {
  Law law;
  RobotState s;
  double worst = 0.0;
  worst_quantized = 0.0;
  CHECK(rig.bring_up(s));  // cycle 0 is the first operational one
  for (std::size_t k = 0; k < kScenarioCycles; ++k) {
    // The read of cycle k is the state after k commands, as in the reference (read before write).
    if (k > 0) CHECK(ok(rig.port->read(s)));
    if (!s.commanding() && rig.ecat_link) {
      const auto& st = rig.ecat_link->stats();
      std::printf("\n  cycle %zu: lost %llu late %llu malformed %llu wkc %llu\n", k, (unsigned long long)st.lost_frames,
                  (unsigned long long)st.late_frames, (unsigned long long)st.malformed_frames,
                  (unsigned long long)st.wkc_mismatches);
    }
    CHECK(s.commanding());
    if (k > 0) {
      Vec14 q;
      q << s.arm[0].q, s.arm[1].q;
      worst = std::max(worst, (q - reference[k - 1]).cwiseAbs().maxCoeff());
      worst_quantized = std::max(worst_quantized, (q - quantized[k - 1]).cwiseAbs().maxCoeff());
      if (trajectory != nullptr) trajectory[k - 1] = q;
    }
    RobotCommand c;
    c.tau = law(s, k);
    const Status w = rig.port->write(c);
    CHECK(ok(w) || w == Status::kSaturated);
  }
  return worst;
}

void check_torque_never_beyond_limits(Rig& rig) {
  CHECK_EQUAL(0u, rig.drives->limit_violations());
  for (std::size_t i = 0; i < cia402::kDrives; ++i) CHECK(rig.drives->max_abs_target(i) <= 1000);
}

Vec14 g_reference[kScenarioCycles];
Vec14 g_quantized[kScenarioCycles];
bool g_reference_done = false;

void make_references() {
  if (!g_reference_done) {
    run_reference(kScenarioCycles, g_reference, false);
    run_reference(kScenarioCycles, g_quantized, true);
    g_reference_done = true;
  }
}

void end_to_end(Transport t, std::uint16_t udp_port, const char* name) {
  Rig rig(t);
  if (!rig.open(udp_port)) {
    if (t == Transport::kEthercatRaw) {
      std::printf("\n  SKIPPED %s: AF_PACKET not permitted here\n", name);
      return;
    }
    FAIL("transport could not be opened");
  }
  make_references();
  double worst_quantized = 0.0;
  const double worst = run_scenario(rig, g_reference, g_quantized, worst_quantized);
  std::printf("\n  %s: worst |q - q_in_process| = %.3g rad, vs quantized in-process %.3g rad, %zu cycles\n", name,
              worst, worst_quantized, kScenarioCycles);
  CHECK(worst <= kToleranceRad);
  // In lock-step every frame arrives in its cycle, so the transport adds nothing to the quantized run.
  CHECK_EQUAL(0u, rig.off_time_frames());
  CHECK_EQUAL(0u, rig.lost_in_transit());
  CHECK(worst_quantized <= kQuantizedToleranceRad);
  check_torque_never_beyond_limits(rig);
  CHECK(rig.drives->plant_steps() >= kScenarioCycles - 1);
}

}  // namespace

TEST_GROUP(FieldbusEndToEnd){};

TEST(FieldbusEndToEnd, CanFdMatchesTheInProcessSimulation) { end_to_end(Transport::kCanFd, 0, "CAN FD"); }
TEST(FieldbusEndToEnd, ClassicCanMatchesTheInProcessSimulation) { end_to_end(Transport::kCanClassic, 0, "classic CAN"); }
TEST(FieldbusEndToEnd, EthercatUdpMatchesTheInProcessSimulation) {
  end_to_end(Transport::kEthercatUdp, 34981, "EtherCAT/UDP");
}
TEST(FieldbusEndToEnd, EthercatRawMatchesTheInProcessSimulationWherePermitted) {
  end_to_end(Transport::kEthercatRaw, 0, "EtherCAT/AF_PACKET");
}

TEST(FieldbusEndToEnd, RealPfCanSocketWhereAVcanInterfaceExists) {
  can::SocketCanCarrier a, b;
  const Status s = a.open("vcan0", true);
  if (s == Status::kNotReady) {
    std::printf("\n  SKIPPED PF_CAN: no vcan0 here (errno %d); the protocol runs over the datagram carrier\n",
                a.last_errno());
    return;
  }
  CHECK(ok(s));
  CHECK(ok(b.open("vcan0", true)));
  can::CanFrame f = can::make_rpdo(3, cia402::RxPdo{0x0F, 123, 10}, true, true);
  CHECK(ok(a.send(f)));
  can::CanFrame g;
  CHECK(ok(b.receive(g, 100'000'000)));
  CHECK_EQUAL(f.id, g.id);
  CHECK_EQUAL(f.len, g.len);
  MEMCMP_EQUAL(f.data, g.data, f.len);
}

// ---- Lock-step ----------------------------------------------------------------------------------------

TEST_GROUP(FieldbusLockstep){};

TEST(FieldbusLockstep, TheSimulatedPacerKeepsItsGridAndSkipsOverrunPeriods) {
  tools::SimulatedClock clock(1'000'000);
  CHECK_EQUAL(0, clock.now_ns());
  clock.wait_next_cycle();
  CHECK_EQUAL(1'000'000, clock.now_ns());
  clock.advance_to(1'200'000);  // work inside the period: the next cycle still starts on the grid
  clock.wait_next_cycle();
  CHECK_EQUAL(2'000'000, clock.now_ns());
  clock.advance_to(12'500'000);  // a 9.5 ms deadline wait in the cycle due at 3 ms: 4..12 ms are gone
  clock.advance_to(5'000'000);   // time never goes back
  CHECK_EQUAL(12'500'000, clock.now_ns());
  clock.wait_next_cycle();       // the overrun cycle starts late, at once
  CHECK_EQUAL(12'500'000, clock.now_ns());
  CHECK_EQUAL(9u, clock.overruns());
  clock.wait_next_cycle();
  CHECK_EQUAL(13'000'000, clock.now_ns());
  CHECK_EQUAL(4u, clock.cycles());
}

TEST(FieldbusLockstep, AStalledHostChangesNothingAndRunsRepeatBitForBit) {
  make_references();
  // q after each of the first kScenarioCycles - 1 commands (the last command's result is not read)
  Vec14 first[kScenarioCycles - 1], stalled[kScenarioCycles - 1];
  for (Transport t : {Transport::kCanClassic, Transport::kEthercatUdp}) {
    double wq = 0.0;
    {
      Rig rig(t);
      rig.timeout_ns = 10'000'000;
      CHECK(rig.open(34995));
      (void)run_scenario(rig, g_reference, g_quantized, wq, first);
    }
    Rig rig(t);
    rig.timeout_ns = 10'000'000;
    StallingPlant stalling(*rig.plant, 150);
    rig.drives_plant = &stalling;
    CHECK(rig.open(34996));
    (void)run_scenario(rig, g_reference, g_quantized, wq, stalled);
    // Bit for bit: the drives' answers, the deadlines and the plant do not see the 30 ms of wall time.
    CHECK(rig.drives->plant_steps() > 150);
    CHECK_EQUAL(0, std::memcmp(first, stalled, sizeof first));
    CHECK_EQUAL(0u, rig.lost_in_transit());
    CHECK_EQUAL(0u, rig.off_time_frames());
  }
}

// ---- Faults ------------------------------------------------------------------------------------------

TEST_GROUP(FieldbusFaults){};

namespace {

/// One line of the run's counters (tools/check-determinism compares them run to run).
void print_counters(const char* what, Rig& rig) {
  std::printf("\n  %s: port cycle %llu phase %d safe cycle %llu, sim time %lld ns, %llu overruns", what,
              (unsigned long long)rig.port->cycle(), int(rig.port->phase()), (unsigned long long)rig.port->safe_cycle(),
              (long long)rig.clock.now_ns(), (unsigned long long)rig.clock.overruns());
  if (rig.can_link) {
    const can::CanLinkStats& k = rig.can_link->stats();
    std::printf(", CAN missing %llu late %llu emcy %llu heartbeat %llu\n", (unsigned long long)k.missing_inputs,
                (unsigned long long)k.late_frames, (unsigned long long)k.emcy, (unsigned long long)k.heartbeat_faults);
  } else {
    const ethercat::EthercatStats& k = rig.ecat_link->stats();
    std::printf(", EtherCAT lost %llu late %llu wkc %llu bad %llu\n", (unsigned long long)k.lost_frames,
                (unsigned long long)k.late_frames, (unsigned long long)k.wkc_mismatches, (unsigned long long)k.bad_cycles);
  }
}

/// Run operational cycles until the port is safe or `cycles` pass; returns the number of cycles run.
int run_until_safe(Rig& rig, int cycles) {
  Law law;
  RobotState s;
  for (int k = 0; k < cycles; ++k) {
    (void)rig.port->read(s);
    if (rig.port->phase() == cia402::PortPhase::kSafe) {
      CHECK(s.arm[0].status == ArmStatus::kFault && s.arm[1].status == ArmStatus::kFault);
      CHECK(rig.port->write(RobotCommand{}) == Status::kWrongState);
      return k;
    }
    RobotCommand c;
    c.tau = law(s, std::size_t(k));
    if (k % 7 == 3) c.tau(2) = NAN;  // now and then a bad command: rejected, never sent
    (void)rig.port->write(c);
  }
  return cycles;
}

void drive_fault(Transport t, std::uint16_t port) {
  Rig rig(t);
  rig.faults.drive_fault_cycle = 400;  // a sim cycle after bring-up (which takes ~60 cycles)
  rig.faults.drive_fault_drive = 10;
  CHECK(rig.open(port));
  CHECK(rig.bring_up());
  const std::uint64_t start = rig.port->cycle();
  run_until_safe(rig, 1000);
  print_counters("drive fault", rig);
  CHECK(rig.port->phase() == cia402::PortPhase::kSafe);
  const auto reason = rig.port->safe_reason();
  CHECK(reason == cia402::SafeReason::kDriveFault || reason == cia402::SafeReason::kLinkFault);
  CHECK_EQUAL(10u, rig.port->safe_drive());
  // The fault was raised in sim cycle 400 (= the port's cycle 400) and reported in that cycle's answers
  // (EMCY on CAN, the statusword's fault bit on both): the safe state in the same cycle.
  CHECK(start < 400);
  CHECK_EQUAL(400u, rig.port->safe_cycle());
  // The other drives are quick-stopped with zero torque.
  Law law;
  RobotState s;
  for (int k = 0; k < 10; ++k) {
    (void)rig.port->read(s);
    (void)rig.port->write(RobotCommand{});
  }
  for (std::size_t i = 0; i < cia402::kDrives; ++i) {
    CHECK_EQUAL(0, rig.port->image().out[i].target_torque);
    if (i != 10) CHECK(rig.drives->device(i).state() == cia402::DriveState::kSwitchOnDisabled);
  }
  CHECK(rig.drives->device(10).state() == cia402::DriveState::kFault);
  // Explicit re-enable resets the fault and brings everything up again.
  CHECK(ok(rig.port->reenable()));
  CHECK(rig.bring_up());
  check_torque_never_beyond_limits(rig);
}

void lost_burst(Transport t, std::uint16_t port, std::uint32_t burst, bool expect_safe) {
  Rig rig(t);
  rig.timeout_ns = 20'000'000;  // each lost cycle waits this long
  rig.port_config.max_missed_inputs = 5;
  rig.max_bad = 5;
  rig.faults.lost_from = 300;
  rig.faults.lost_count = burst;
  CHECK(rig.open(port));
  CHECK(rig.bring_up());
  run_until_safe(rig, 400);
  print_counters(expect_safe ? "long burst" : "short burst", rig);
  if (expect_safe) {
    CHECK(rig.port->phase() == cia402::PortPhase::kSafe);
    const auto r = rig.port->safe_reason();
    CHECK(r == cia402::SafeReason::kLostInputs || r == cia402::SafeReason::kLinkFault);
    // 5 tolerated, the 6th lost cycle (300 + 5) is one too many.
    CHECK_EQUAL(300u + 5u, rig.port->safe_cycle());
  } else {
    CHECK(rig.port->phase() == cia402::PortPhase::kOperational);
  }
  CHECK_EQUAL(0u, rig.lost_in_transit());
  check_torque_never_beyond_limits(rig);
}

}  // namespace

TEST(FieldbusFaults, DriveFaultOverCanReachesTheSafeStateInOneCycle) { drive_fault(Transport::kCanFd, 0); }
TEST(FieldbusFaults, DriveFaultOverEthercatReachesTheSafeStateInOneCycle) {
  drive_fault(Transport::kEthercatUdp, 34982);
}
TEST(FieldbusFaults, LostTpdoBurstOverTheLimitIsSafeUnderTheLimitRides) {
  lost_burst(Transport::kCanClassic, 0, 30, true);
  lost_burst(Transport::kCanFd, 0, 3, false);
}
TEST(FieldbusFaults, LostEthercatFramesOverTheLimitIsSafeUnderTheLimitRides) {
  lost_burst(Transport::kEthercatUdp, 34983, 30, true);
  lost_burst(Transport::kEthercatUdp, 34984, 3, false);
}

TEST(FieldbusFaults, WorkingCounterMismatchOverTheLimitIsSafe) {
  for (std::uint32_t burst : {4u, 30u}) {
    Rig rig(Transport::kEthercatUdp);
    rig.max_bad = 5;
    rig.port_config.max_missed_inputs = 100;  // the link's own bad-cycle limit decides here
    rig.faults.wrong_wkc_from = 300;
    rig.faults.wrong_wkc_count = burst;
    CHECK(rig.open(std::uint16_t(34985 + burst)));
    CHECK(rig.bring_up());
    run_until_safe(rig, 400);
    print_counters("WKC mismatches", rig);
    CHECK(rig.ecat_link->stats().wkc_mismatches >= std::min<std::uint64_t>(burst, 6));
    if (burst > 5) {
      CHECK(rig.port->phase() == cia402::PortPhase::kSafe);
      CHECK(rig.port->safe_reason() == cia402::SafeReason::kLinkFault);
      CHECK(rig.port->safe_cycle() == 300 + 5);  // the 6th bad cycle in a row
    } else {
      CHECK(rig.port->phase() == cia402::PortPhase::kOperational);
      CHECK_EQUAL(0u, rig.ecat_link->stats().consecutive_bad);
    }
  }
}

TEST(FieldbusFaults, LateFramesAreRejectedAndCounted) {
  for (Transport t : {Transport::kCanFd, Transport::kEthercatUdp}) {
    Rig rig(t);
    rig.timeout_ns = 10'000'000;
    rig.faults.late_from = 300;
    rig.faults.late_count = 3;
    rig.faults.late_delay_ns = 25'000'000;  // after the master's deadline
    CHECK(rig.open(34990));
    CHECK(rig.bring_up());
    run_until_safe(rig, 400);
    print_counters("late answers", rig);
    CHECK(rig.port->phase() == cia402::PortPhase::kOperational);
    // On simulated time the 3 late cycles are exact: each one's answers miss the 10 ms deadline and arrive
    // 15 ms after it, in a later cycle, where the link counts and drops them. CAN FD: one TPDO per drive.
    if (rig.can_link) {
      CHECK_EQUAL(3u * cia402::kDrives, rig.can_link->stats().late_frames);
      CHECK_EQUAL(3u * cia402::kDrives, rig.can_link->stats().missing_inputs);
    } else {
      CHECK_EQUAL(3u, rig.ecat_link->stats().late_frames);
      CHECK_EQUAL(3u, rig.ecat_link->stats().lost_frames);
      CHECK_EQUAL(3u, rig.ecat_link->stats().bad_cycles);
    }
    CHECK_EQUAL(0u, rig.lost_in_transit());
    check_torque_never_beyond_limits(rig);
  }
}
