// The FRI robot port against the emulated KRC, lock-step (deterministic, independent of the machine's
// load): KUKA start-up, gravity subtraction, the port contract, and supervision under injected faults.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>

#include "fri_rig.hpp"
#include "test_helpers.hpp"

using namespace coop;
using namespace coop::hal;
using namespace coop::hal::fri;
using coop::test::HoldLaw;
using coop::test::LockstepRig;

namespace {

/// Runs read/law/write and checks every command sent: finite, within limits, answers in order.
struct Loop {
  explicit Loop(LockstepRig& r) : rig(r) {}
  LockstepRig& rig;
  HoldLaw law;
  RobotState s;
  RobotCommand c;
  std::uint64_t sent[2] = {0, 0};
  int last_refl[2] = {-1, -1};
  bool answers_in_order = true;
  bool commands_sane = true;

  Status step() {
    const Status rs = rig.port->read(s);
    c.tau = law.tau(s);
    (void)rig.port->write(c);
    for (std::size_t a = 0; a < 2; ++a) {
      const FriArmCounters& k = rig.port->counters(a);
      if (k.commands_sent == sent[a]) continue;
      sent[a] = k.commands_sent;
      const FriCommand& cmd = rig.port->last_command(a);
      const int refl = cmd.head.refl_seq_count;
      // every answer to a newer measurement than the last one (never twice, never backwards)
      if (last_refl[a] >= 0 && sequence_delta(std::uint16_t(last_refl[a]), std::uint16_t(refl)) <= 0)
        answers_in_order = false;
      last_refl[a] = refl;
      for (std::size_t j = 0; j < 7; ++j) {
        const float t = cmd.cmd.add_jnt_trq[j];
        if (!std::isfinite(t) || std::fabs(t) > rig.port->config().tau_max(Eigen::Index(7 * a + j)) ||
            !std::isfinite(cmd.cmd.jnt_pos[j]) ||
            std::fabs(cmd.cmd.jnt_pos[j]) > rig.port->config().q_max(Eigen::Index(j)))
          commands_sane = false;
      }
    }
    return rs;
  }
  /// Step until commanding (bounded); the number of cycles it took, -1 if never.
  int until_commanding(int limit = 2000) {
    for (int i = 0; i < limit; ++i) {
      (void)step();
      if (rig.port->phase() == FriPortPhase::kCommanding) return i + 1;
    }
    return -1;
  }
};

void check_krc_received_only_sane_commands(const LockstepRig& rig) {
  for (std::size_t a = 0; a < 2; ++a) {
    CHECK_EQUAL(0u, rig.krc.stats(a).cmd_invalid);
    CHECK_EQUAL(0u, rig.krc.stats(a).limit_violations);
    CHECK_EQUAL(0u, rig.krc.stats(a).cmd_duplicate);
  }
}

}  // namespace

TEST_GROUP(FriPort){};

TEST(FriPort, StartUpMonitorQualityCommandWithoutJumps) {
  LockstepRig rig;
  Loop loop{rig};
  FriPortPhase last = rig.port->phase();
  CHECK(last == FriPortPhase::kWaitMonitor);
  int order_ok = 1;
  for (int i = 0; i < 400; ++i) {
    (void)loop.step();
    const FriPortPhase p = rig.port->phase();
    if (p != last) {
      if (int(p) != int(last) + 1) order_ok = 0;  // phases in KUKA's order, none skipped
      last = p;
    }
    if (p != FriPortPhase::kCommanding) {
      // while switching: the measured positions echoed, nothing added, nothing commanded
      for (std::size_t a = 0; a < 2; ++a) {
        const FriCommand& c = rig.port->last_command(a);
        for (std::size_t j = 0; j < 7; ++j) {
          CHECK_EQUAL(0.0f, c.cmd.add_jnt_trq[j]);
          CHECK_EQUAL(0.0f, c.cmd.jnt_stiffness[j]);
          CHECK(c.cmd.jnt_pos[j] == rig.port->measurement(a).data.msr_jnt_pos[j]);
        }
        CHECK(loop.s.arm[a].status != ArmStatus::kCommanding);
      }
    }
  }
  CHECK_EQUAL(1, order_ok);
  CHECK(rig.port->phase() == FriPortPhase::kCommanding);
  CHECK(loop.s.commanding());
  for (std::size_t a = 0; a < 2; ++a) {
    CHECK(rig.krc.state(a) == FriState::kCommand);
    CHECK(rig.krc.quality(a) == FriQuality::kPerfect);
    CHECK_EQUAL(1u, rig.krc.stats(a).starts);
    CHECK_EQUAL(0u, rig.krc.stats(a).position_jumps);
    CHECK_EQUAL(0u, rig.port->counters(a).bad_cycles - rig.port->counters(a).low_quality);
  }
  check_krc_received_only_sane_commands(rig);
  // the hold law keeps the arms at home through the switch: nothing jumped
  const Vec14 q0 = coop::test::home_q(rig.scene.model);
  CHECK((rig.plant.state().q - q0).cwiseAbs().maxCoeff() < 0.01);
}

TEST(FriPort, TheKrcGravityIsSubtractedAndTheMotorTorqueIsTheLaws) {
  LockstepRig rig;
  Loop loop{rig};
  CHECK(loop.until_commanding() > 0);
  for (int i = 0; i < 50; ++i) (void)loop.step();
  for (std::size_t a = 0; a < 2; ++a) {
    const FriCommand& c = rig.port->last_command(a);
    const FriMeasurement& m = rig.port->measurement(a);
    for (std::size_t j = 0; j < 7; ++j) {
      const double expected = loop.c.tau(Eigen::Index(7 * a + j)) - double(m.data.gravity[j]);
      DOUBLES_EQUAL(expected, double(c.cmd.add_jnt_trq[j]), 1e-4 * (1 + std::fabs(expected)));
      CHECK(std::fabs(m.data.gravity[j]) > 0.0f || j == 0 || j == 6);  // the KRC does report gravity
    }
  }
  // the KRC adds its gravity back: the plant's motor torque is the law's torque (float rounding)
  (void)rig.link->now_ns();
  const Vec14 tau_law = loop.c.tau;
  rig.link->wait_until(rig.link->now_ns() + 1000000);  // the KRC's next cycle applies it
  COOP_CHECK_NEAR_MAT(tau_law, rig.krc.motor_torque(), 1e-3);
}

TEST(FriPort, WriteContract) {
  LockstepRig rig;
  Loop loop{rig};
  CHECK(loop.until_commanding() > 0);
  RobotCommand c;
  CHECK(rig.port->write(c) == Status::kWrongState);  // no read in this cycle
  RobotState s;
  CHECK(ok(rig.port->read(s)));
  c.tau = loop.law.tau(s);
  const Vec14 good = c.tau;
  CHECK(ok(rig.port->write(c)));
  CHECK(ok(rig.port->read(s)));
  c.tau(3) = NAN;
  CHECK(rig.port->write(c) == Status::kNonFinite);
  // the held torque was sent instead
  DOUBLES_EQUAL(good(3) - double(rig.port->measurement(0).data.gravity[3]),
                double(rig.port->last_command(0).cmd.add_jnt_trq[3]), 1e-3);
  CHECK_EQUAL(1u, rig.port->port_counters().rejected_writes);
  CHECK(ok(rig.port->read(s)));
  c.tau = good;
  c.tau(8) = 1e4;
  CHECK(rig.port->write(c) == Status::kSaturated);
  CHECK(std::fabs(rig.port->last_command(1).cmd.add_jnt_trq[1]) <= 176.0f);
  // a cycle without write: counted as missed
  CHECK(ok(rig.port->read(s)));
  CHECK(ok(rig.port->read(s)));
  CHECK_EQUAL(1u, rig.port->port_counters().missed_writes);
  check_krc_received_only_sane_commands(rig);
}

TEST(FriPort, BurstLongerThanTheLimitEntersTheSafeStateWithinTheLimit) {
  FriPortConfig pc;
  pc.max_consecutive_bad_cycles = 10;
  LockstepRig rig({}, pc);
  Loop loop{rig};
  CHECK(loop.until_commanding() > 0);
  for (int i = 0; i < 100; ++i) (void)loop.step();
  // a burst of 9 (one less than the limit) on arm 2: no safe state
  fri_sim::KrcFaults f;
  f.arm_mask = 0x2;
  f.burst_start_cycle = rig.krc.cycle();
  f.burst_length = 9;
  rig.krc.set_faults(f);
  for (int i = 0; i < 200; ++i) (void)loop.step();
  CHECK(rig.port->phase() == FriPortPhase::kCommanding);
  CHECK_EQUAL(9u, rig.port->counters(1).max_consecutive_bad);
  CHECK(rig.port->counters(1).timeouts >= 9);
  // a burst of 40: the safe state at the 10th bad cycle
  f.burst_start_cycle = rig.krc.cycle();
  f.burst_length = 40;
  rig.krc.set_faults(f);
  int cycles_to_safe = -1;
  for (int i = 0; i < 100; ++i) {
    const Status st = loop.step();
    if (rig.port->in_safe_state()) {
      cycles_to_safe = i + 1;
      CHECK(st == Status::kWrongState);
      break;
    }
  }
  CHECK(cycles_to_safe > 0);
  CHECK(cycles_to_safe <= 10);
  CHECK(loop.s.arm[0].status == ArmStatus::kFault);
  CHECK(loop.s.arm[1].status == ArmStatus::kFault);
  // safe: the arms are held (stiffness, no added torque), the start request is withdrawn
  for (int i = 0; i < 100; ++i) CHECK(loop.step() == Status::kWrongState);
  const FriCommand& hold = rig.port->last_command(0);
  CHECK(hold.cmd.jnt_stiffness[0] > 0.0f);
  CHECK_EQUAL(0.0f, hold.cmd.add_jnt_trq[0]);
  CHECK_EQUAL(0, hold.krl.bool_data & kKrlBoolStartRequest);
  CHECK(rig.krc.state(0) == FriState::kMonitor);  // the KRL program called friStop
  CHECK(rig.port->in_safe_state());                 // and it stays safe until re-enabled
  CHECK(loop.answers_in_order);
  CHECK(loop.commands_sane);
  check_krc_received_only_sane_commands(rig);
  // explicit re-enable: the start-up runs again and commanding resumes
  CHECK(ok(rig.port->reenable()));
  CHECK(rig.port->reenable() == Status::kWrongState);
  CHECK(loop.until_commanding() > 0);
  CHECK_EQUAL(1u, rig.port->port_counters().safe_entries);
  CHECK_EQUAL(2u, rig.krc.stats(0).starts);
  const Vec14 q0 = coop::test::home_q(rig.scene.model);
  CHECK((rig.plant.state().q - q0).cwiseAbs().maxCoeff() < 0.02);
}

TEST(FriPort, DuplicatesReorderedAndDelayedAreNeverAppliedTwiceOrOutOfOrder) {
  fri_sim::KrcEmulatorConfig kc;
  kc.quality.perfect_miss = 0.2;  // the reordering costs answers; keep the start-up quality reachable
  kc.quality.ok_miss = 0.3;
  kc.quality.bad_miss = 0.4;
  LockstepRig rig(kc);
  Loop loop{rig};
  CHECK(loop.until_commanding() > 0);
  fri_sim::KrcFaults f;
  f.duplicate_rate = 0.2;
  f.reorder_rate = 0.05;
  f.delay_rate = 0.02;
  f.delay_cycles = 2;
  f.seed = 7;
  rig.krc.set_faults(f);
  std::uint16_t last_seq[2] = {rig.port->measurement(0).head.send_seq_count,
                               rig.port->measurement(1).head.send_seq_count};
  bool measurements_in_order = true;
  std::uint64_t accepted[2] = {rig.port->counters(0).accepted, rig.port->counters(1).accepted};
  for (int i = 0; i < 1200; ++i) {
    if (i % 40 == 20) rig.link->stall(2);  // the remote falls behind: two queued, the older late
    (void)loop.step();
    for (std::size_t a = 0; a < 2; ++a) {
      if (rig.port->counters(a).accepted == accepted[a]) continue;
      accepted[a] = rig.port->counters(a).accepted;
      const std::uint16_t seq = rig.port->measurement(a).head.send_seq_count;
      if (sequence_delta(last_seq[a], seq) <= 0) measurements_in_order = false;
      last_seq[a] = seq;
    }
  }
  CHECK(measurements_in_order);
  CHECK(loop.answers_in_order);
  CHECK(loop.commands_sane);
  for (std::size_t a = 0; a < 2; ++a) {
    const FriArmCounters& k = rig.port->counters(a);
    CHECK(k.duplicate > 100);
    CHECK(k.reordered > 10);
    CHECK(k.late >= 20);  // 30 stalls (some coincide with a dropped or reordered datagram)
    // a copy of a datagram that was itself reordered or delayed counts as reordered
    CHECK(k.duplicate <= rig.krc.stats(a).msr_duplicated);
    CHECK(k.duplicate + k.reordered >= rig.krc.stats(a).msr_duplicated);
  }
  check_krc_received_only_sane_commands(rig);
  CHECK(rig.port->phase() == FriPortPhase::kCommanding);
}

TEST(FriPort, QualityUnacceptableStopsCommanding) {
  FriPortConfig pc;
  pc.max_consecutive_bad_cycles = 30;
  LockstepRig rig({}, pc);
  Loop loop{rig};
  CHECK(loop.until_commanding() > 0);
  for (int i = 0; i < 50; ++i) (void)loop.step();
  fri_sim::KrcFaults f;
  f.arm_mask = 0x2;
  f.force_quality = int(FriQuality::kUnacceptable);
  f.force_from_cycle = rig.krc.cycle();
  f.force_to_cycle = rig.krc.cycle() + 20;
  rig.krc.set_faults(f);
  for (int i = 0; i < 20; ++i) {
    (void)loop.step();
    // the measurement says UNACCEPTABLE: arm 2 is not commanded (nothing added), arm 1 goes on
    CHECK(rig.port->measurement(1).intf.quality == FriQuality::kUnacceptable);
    CHECK(loop.s.arm[1].status == ArmStatus::kMonitoring);
    for (std::size_t j = 0; j < 7; ++j) CHECK_EQUAL(0.0f, rig.port->last_command(1).cmd.add_jnt_trq[j]);
    CHECK(loop.s.arm[0].status == ArmStatus::kCommanding);
  }
  CHECK(rig.krc.state(1) == FriState::kMonitor);  // the KRC dropped to monitor itself
  CHECK_EQUAL(1u, rig.krc.stats(1).stops);
  CHECK(rig.port->counters(1).low_quality >= 20);
  CHECK(!rig.port->in_safe_state());
  // quality back before the limit: the KRL program restarts (request still set) and commanding resumes
  for (int i = 0; i < 100 && !loop.s.commanding(); ++i) (void)loop.step();
  CHECK(loop.s.commanding());
  CHECK(!rig.port->in_safe_state());
  CHECK_EQUAL(2u, rig.krc.stats(1).starts);
  // UNACCEPTABLE for longer than the limit: the safe state
  f.force_from_cycle = rig.krc.cycle();
  f.force_to_cycle = rig.krc.cycle() + 100;
  rig.krc.set_faults(f);
  for (int i = 0; i < 60; ++i) (void)loop.step();
  CHECK(rig.port->in_safe_state());
  CHECK_EQUAL(0.0, rig.krc.applied_add_torque().tail<7>().cwiseAbs().maxCoeff());
  check_krc_received_only_sane_commands(rig);
}

TEST(FriPort, CorruptedAndTruncatedDatagramsAreRejectedAndCounted) {
  LockstepRig rig;
  Loop loop{rig};
  CHECK(loop.until_commanding() > 0);
  fri_sim::KrcFaults f;
  f.corrupt_rate = 0.03;  // every invalid measurement costs an answer: keep the KRC's miss rate < 10 %
  f.truncate_rate = 0.03;
  f.seed = 11;
  rig.krc.set_faults(f);
  for (int i = 0; i < 1200; ++i) (void)loop.step();
  for (std::size_t a = 0; a < 2; ++a) {
    const FriArmCounters& k = rig.port->counters(a);
    CHECK(k.truncated > 20);
    CHECK(k.invalid >= k.truncated);
    // corrupted bytes were injected; most hit a float's mantissa and decode (harmless or, when large,
    // caught as implausible); those in the header, an exponent or an enum are rejected
    CHECK(rig.krc.stats(a).msr_corrupted > 20);
    CHECK_EQUAL(k.received, k.accepted + k.invalid + k.implausible + k.duplicate + k.reordered);
  }
  CHECK(loop.commands_sane);
  CHECK(loop.answers_in_order);
  check_krc_received_only_sane_commands(rig);
  CHECK(rig.port->phase() == FriPortPhase::kCommanding);
  const Vec14 q0 = coop::test::home_q(rig.scene.model);
  CHECK((rig.plant.state().q - q0).cwiseAbs().maxCoeff() < 0.02);
}

TEST(FriPort, ACorruptedPositionOffItsPredictionNeverReachesTheController) {
  // the same stream of corrupted datagrams with and without the prediction check: the velocity bound alone
  // lets a corrupted position through that is up to qd_plausible_max dt (4 mrad) off; with the check the
  // port's positions stay within its bound of the plant's
  double worst[2] = {0, 0};
  std::uint64_t implausible[2] = {0, 0};
  for (int checked = 0; checked < 2; ++checked) {
    hal::fri::FriPortConfig pc;
    if (!checked) pc.qdd_plausible_max = 1e12;
    LockstepRig rig({}, pc);
    Loop loop{rig};
    CHECK(loop.until_commanding() > 0);
    fri_sim::KrcFaults f;
    f.corrupt_rate = 0.05;
    f.seed = 11;
    rig.krc.set_faults(f);
    for (int i = 0; i < 2000; ++i) {
      (void)loop.step();
      Vec14 q_port;
      q_port << loop.s.arm[0].q, loop.s.arm[1].q;
      worst[checked] = std::max(worst[checked], (q_port - rig.plant.state().q).cwiseAbs().maxCoeff());
    }
    implausible[checked] = rig.port->counters(0).implausible + rig.port->counters(1).implausible;
    CHECK(rig.port->phase() == FriPortPhase::kCommanding);
  }
  std::printf("\n  corrupted positions: worst error %.3f mrad without the prediction check, %.3f mrad with it "
              "(%llu / %llu implausible)\n",
              1e3 * worst[0], 1e3 * worst[1], (unsigned long long)implausible[0], (unsigned long long)implausible[1]);
  CHECK(implausible[1] > implausible[0]);
  CHECK(worst[0] > 1e-3);
  // the bound 1.5 qdd dt^2 + 1e-4 rad, plus the one cycle the held arms move between measurement and truth
  CHECK(worst[1] < 1.5 * 100.0 * 1e-6 + 1e-4 + 1e-4);
}

// The program's controlled stop: the start request cleared in the KRL data, the law's torque kept while a
// KRC is still in COMMAND (the plate does not drop), then both KRCs in MONITOR holding the arms, and no new
// friStart until the program re-enables; with the KRL program waiting for the request and with auto-start.
TEST(FriPort, RequestStopClearsTheStartRequestKeepsTheTorqueUntilFriStopThenTheKrcsHold) {
  for (const bool auto_start : {false, true}) {
    fri_sim::KrcEmulatorConfig kc;
    kc.auto_start = auto_start;
    LockstepRig rig(kc);
    Loop loop{rig};
    CHECK(loop.until_commanding() > 0);
    for (int i = 0; i < 50; ++i) (void)loop.step();
    CHECK(rig.port->request_stop() == Status::kBusy);
    CHECK(rig.port->phase() == FriPortPhase::kStopping);
    int cycles_to_stop = -1, torque_cycles = 0;
    for (int i = 0; i < 100 && cycles_to_stop < 0; ++i) {
      const bool in_command = rig.krc.state(0) == FriState::kCommand;
      (void)loop.step();
      for (std::size_t a = 0; a < 2; ++a) {
        const FriCommand& c = rig.port->last_command(a);
        CHECK_EQUAL(0, c.krl.bool_data & kKrlBoolStartRequest);
        if (a == 0 && in_command && rig.port->measurement(0).intf.state == FriState::kCommand) {
          const double expected = loop.c.tau(1) - double(rig.port->measurement(0).data.gravity[1]);
          DOUBLES_EQUAL(expected, double(c.cmd.add_jnt_trq[1]), 1e-4 * (1 + std::fabs(expected)));
          ++torque_cycles;
        }
      }
      if (ok(rig.port->request_stop())) cycles_to_stop = i + 1;
    }
    CHECK(cycles_to_stop > 0);
    CHECK(cycles_to_stop <= 5);  // the KRL program's friStop in the next cycles
    CHECK(torque_cycles >= 1);   // the law's torque until then
    CHECK(rig.port->phase() == FriPortPhase::kStopped);
    for (int i = 0; i < 500; ++i) (void)loop.step();  // stays stopped: no friStart, the KRCs hold
    for (std::size_t a = 0; a < 2; ++a) {
      CHECK(rig.krc.state(a) == FriState::kMonitor);
      CHECK_EQUAL(1u, rig.krc.stats(a).starts);
      CHECK_EQUAL(1u, rig.krc.stats(a).stops);
      CHECK(loop.s.arm[a].status == ArmStatus::kMonitoring);
      CHECK_EQUAL(0.0f, rig.port->last_command(a).cmd.add_jnt_trq[0]);
    }
    CHECK(rig.port->phase() == FriPortPhase::kStopped);
    CHECK_EQUAL(0u, rig.port->port_counters().safe_entries);
    const Vec14 q0 = coop::test::home_q(rig.scene.model);
    CHECK((rig.plant.state().q - q0).cwiseAbs().maxCoeff() < 0.02);
    check_krc_received_only_sane_commands(rig);
    // re-enabled: the whole start-up again
    CHECK(ok(rig.port->reenable()));
    CHECK(loop.until_commanding() > 0);
    CHECK_EQUAL(2u, rig.krc.stats(0).starts);
  }
}
