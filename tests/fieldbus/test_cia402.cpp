// CiA 402: statusword decoding against the table of the profile (parsed from its "x0xx 0000" patterns),
// every transition and every forbidden transition of the device state machine, fault reaction and reset,
// the master's controlword choice, scaling round trips, the PDO layout, and the robot port's bring-up
// and safe state over an in-memory link of 14 devices.
#include <cmath>
#include <cstring>

#include "coop/hal/cia402/cia402_port.hpp"
#include "test_helpers.hpp"

using namespace coop;
using namespace coop::hal;
using namespace coop::hal::cia402;

namespace {

// The table of docs/fieldbus.md / the profile, as text: bit 7 .. bit 0, x = don't care.
struct Pattern {
  const char* bits;
  DriveState state;
};
const Pattern kTable[] = {
    {"x0xx0000", DriveState::kNotReadyToSwitchOn}, {"x1xx0000", DriveState::kSwitchOnDisabled},
    {"x01x0001", DriveState::kReadyToSwitchOn},    {"x01x0011", DriveState::kSwitchedOn},
    {"x01x0111", DriveState::kOperationEnabled},   {"x00x0111", DriveState::kQuickStopActive},
    {"x0xx1111", DriveState::kFaultReactionActive}, {"x0xx1000", DriveState::kFault},
};

bool matches(const char* bits, std::uint16_t sw) {
  for (int k = 0; k < 8; ++k) {
    const char c = bits[k];
    const int bit = 7 - k;
    if (c == 'x') continue;
    if (((sw >> bit) & 1) != (c == '1' ? 1 : 0)) return false;
  }
  return true;
}

const DriveState kStates[] = {DriveState::kNotReadyToSwitchOn, DriveState::kSwitchOnDisabled,
                              DriveState::kReadyToSwitchOn,   DriveState::kSwitchedOn,
                              DriveState::kOperationEnabled,  DriveState::kQuickStopActive,
                              DriveState::kFaultReactionActive, DriveState::kFault};

/// Put a device into `target` through the legal path (reference for the transition table).
void drive_to(DriveDevice& d, DriveState target) {
  d.power_on();
  if (target == DriveState::kNotReadyToSwitchOn) return;
  (void)d.step();  // 1
  switch (target) {
    case DriveState::kSwitchOnDisabled: return;
    case DriveState::kReadyToSwitchOn: (void)d.apply(0x06); return;
    case DriveState::kSwitchedOn: (void)d.apply(0x06); (void)d.apply(0x07); return;
    case DriveState::kOperationEnabled: (void)d.apply(0x06); (void)d.apply(0x07); (void)d.apply(0x0F); return;
    case DriveState::kQuickStopActive:
      (void)d.apply(0x06); (void)d.apply(0x07); (void)d.apply(0x0F); (void)d.apply(0x02); return;
    case DriveState::kFaultReactionActive: d.raise_fault(0x2310); return;
    case DriveState::kFault: d.raise_fault(0x2310); (void)d.step(); return;
    default: return;
  }
}

}  // namespace

TEST_GROUP(Cia402Statusword){};

TEST(Cia402Statusword, DecodesAllPatternsOfTheTableAndIgnoresDontCareBits) {
  int per_state[9] = {};
  for (std::uint32_t sw = 0; sw <= 0xFFFFu; ++sw) {
    DriveState expected = DriveState::kUnknown;
    int hits = 0;
    for (const Pattern& p : kTable) {
      if (matches(p.bits, std::uint16_t(sw))) {
        expected = p.state;
        ++hits;
      }
    }
    CHECK(hits <= 1);  // the table is unambiguous
    const DriveState got = decode_statusword(std::uint16_t(sw));
    if (got != expected) {
      char msg[96];
      std::snprintf(msg, sizeof msg, "sw 0x%04x: %s, expected %s", unsigned(sw), to_string(got), to_string(expected));
      FAIL(msg);
    }
    ++per_state[int(got)];
  }
  // Each defined state has 2^(16 - fixed bits) words: 16 - 5 = 2048 or 16 - 6 = 1024... all non-zero.
  for (int s = 0; s < 8; ++s) CHECK(per_state[s] > 0);
}

TEST(Cia402Statusword, EncodeDecodesToTheSameState) {
  for (DriveState s : kStates) CHECK(decode_statusword(encode_statusword(s)) == s);
  CHECK(decode_statusword(encode_statusword(DriveState::kUnknown)) == DriveState::kUnknown);
  STRCMP_EQUAL("operation enabled", to_string(DriveState::kOperationEnabled));
}

TEST(Cia402Statusword, ControlwordCommands) {
  CHECK(decode_controlword(0x06) == Command::kShutdown);
  CHECK(decode_controlword(0x0E) == Command::kShutdown);  // bit 3 don't care
  CHECK(decode_controlword(0x07) == Command::kSwitchOn);
  CHECK(decode_controlword(0x0F) == Command::kEnableOperation);
  CHECK(decode_controlword(0x00) == Command::kDisableVoltage);
  CHECK(decode_controlword(0x0D) == Command::kDisableVoltage);  // bit 1 = 0
  CHECK(decode_controlword(0x02) == Command::kQuickStop);
  CHECK(decode_controlword(0x0B) == Command::kQuickStop);  // bits 2..1 = 01
  CHECK(decode_controlword(0x80) == Command::kFaultReset);
  CHECK(decode_controlword(0x8F) == Command::kFaultReset);
}

TEST_GROUP(Cia402Device){};

TEST(Cia402Device, EveryTransitionAndEveryForbiddenTransition) {
  // Rows: from-state; columns: disable voltage 0x00, quick stop 0x02, shutdown 0x06, switch on 0x07,
  // enable operation 0x0F, fault reset 0x80 (rising edge). Expected next state and transition number
  // (0: forbidden, the state stays). Written from the CiA 402 state diagram, not from the code.
  const std::uint16_t cws[6] = {0x00, 0x02, 0x06, 0x07, 0x0F, 0x80};
  using S = DriveState;
  struct Row {
    S from;
    S to[6];
    int transition[6];
  };
  const Row rows[] = {
      {S::kNotReadyToSwitchOn, {S::kNotReadyToSwitchOn, S::kNotReadyToSwitchOn, S::kNotReadyToSwitchOn,
                                S::kNotReadyToSwitchOn, S::kNotReadyToSwitchOn, S::kNotReadyToSwitchOn},
       {0, 0, 0, 0, 0, 0}},
      {S::kSwitchOnDisabled, {S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kReadyToSwitchOn,
                              S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kSwitchOnDisabled},
       {0, 0, 2, 0, 0, 0}},
      {S::kReadyToSwitchOn, {S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kReadyToSwitchOn,
                             S::kSwitchedOn, S::kOperationEnabled, S::kReadyToSwitchOn},
       {7, 7, 0, 3, 34, 0}},
      {S::kSwitchedOn, {S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kReadyToSwitchOn, S::kSwitchedOn,
                        S::kOperationEnabled, S::kSwitchedOn},
       {10, 10, 6, 0, 4, 0}},
      {S::kOperationEnabled, {S::kSwitchOnDisabled, S::kQuickStopActive, S::kReadyToSwitchOn, S::kSwitchedOn,
                              S::kOperationEnabled, S::kOperationEnabled},
       {9, 11, 8, 5, 0, 0}},
      {S::kQuickStopActive, {S::kSwitchOnDisabled, S::kQuickStopActive, S::kQuickStopActive,
                             S::kQuickStopActive, S::kQuickStopActive, S::kQuickStopActive},
       {12, 0, 0, 0, 0, 0}},
      {S::kFaultReactionActive, {S::kFaultReactionActive, S::kFaultReactionActive, S::kFaultReactionActive,
                                 S::kFaultReactionActive, S::kFaultReactionActive, S::kFaultReactionActive},
       {0, 0, 0, 0, 0, 0}},
      {S::kFault, {S::kFault, S::kFault, S::kFault, S::kFault, S::kFault, S::kSwitchOnDisabled},
       {0, 0, 0, 0, 0, 15}},
  };
  for (const Row& r : rows) {
    for (int c = 0; c < 6; ++c) {
      DriveDevice d;
      drive_to(d, r.from);
      CHECK(d.state() == r.from);
      const int t = d.apply(cws[c]);
      if (d.state() != r.to[c] || t != r.transition[c]) {
        char msg[128];
        std::snprintf(msg, sizeof msg, "from %s cw 0x%02x: %s (t %d), expected %s (t %d)", to_string(r.from),
                      unsigned(cws[c]), to_string(d.state()), t, to_string(r.to[c]), r.transition[c]);
        FAIL(msg);
      }
    }
  }
}

TEST(Cia402Device, AutomaticTransitionsAndTorqueOnlyInCstOperationEnabled) {
  DriveDevice d;
  d.power_on();
  CHECK(d.state() == DriveState::kNotReadyToSwitchOn);
  CHECK_EQUAL(1, d.step());
  CHECK(d.state() == DriveState::kSwitchOnDisabled);
  CHECK_EQUAL(0, d.step());
  drive_to(d, DriveState::kOperationEnabled);
  CHECK_FALSE(d.torque_enabled());  // mode not CST yet
  d.set_mode(mode::kCyclicSyncTorque);
  CHECK(d.torque_enabled());
  CHECK_EQUAL(11, d.apply(controlword::kQuickStop));
  CHECK_FALSE(d.torque_enabled());
  CHECK_EQUAL(0, d.step());   // quick stop takes 2 cycles by default
  CHECK_EQUAL(12, d.step());  // then switch on disabled
  CHECK(d.state() == DriveState::kSwitchOnDisabled);
}

TEST(Cia402Device, QuickStopResumeOnlyWithTheOptionCode) {
  DriveDevice::Options o;
  o.quick_stop_can_resume = true;
  DriveDevice d(o);
  drive_to(d, DriveState::kQuickStopActive);
  CHECK_EQUAL(16, d.apply(0x0F));
  CHECK(d.state() == DriveState::kOperationEnabled);
}

TEST(Cia402Device, FaultReactionFromEveryStateAndResetOnlyOnARisingEdge) {
  for (DriveState s : kStates) {
    DriveDevice d;
    drive_to(d, s);
    d.raise_fault(0x7500);
    CHECK(d.state() == DriveState::kFaultReactionActive || (s == DriveState::kFault && d.state() == s));
    CHECK_EQUAL(0, d.apply(0x0F));  // nothing but the reaction
    (void)d.step();
    CHECK(d.state() == DriveState::kFault);
    CHECK_EQUAL(0x7500, d.error_code());
    CHECK_EQUAL(0, d.apply(0x06));  // forbidden in fault
  }
  DriveDevice d;
  drive_to(d, DriveState::kFault);
  CHECK_EQUAL(15, d.apply(0x80));
  CHECK(d.state() == DriveState::kSwitchOnDisabled);
  CHECK_EQUAL(0, d.error_code());
  // Bit 7 held high: no command executes, and a new fault is not reset without a new edge.
  CHECK_EQUAL(0, d.apply(0x86));
  CHECK(d.state() == DriveState::kSwitchOnDisabled);
  d.raise_fault(1);
  (void)d.step();
  CHECK_EQUAL(0, d.apply(0x80));
  CHECK(d.state() == DriveState::kFault);
  CHECK_EQUAL(0, d.apply(0x00));
  CHECK_EQUAL(15, d.apply(0x80));
}

TEST_GROUP(Cia402Master){};

TEST(Cia402Master, BringsADeviceFromEveryStateToOperationEnabledAndBackToDisabled) {
  for (DriveState s : kStates) {
    DriveDevice d;
    drive_to(d, s);
    std::uint16_t cw = 0;
    int cycles = 0;
    for (; cycles < 20 && d.state() != DriveState::kOperationEnabled; ++cycles) {
      cw = next_controlword(d.state(), DriveTarget::kOperationEnabled, cw, true);
      (void)d.apply(cw);
      (void)d.step();
    }
    CHECK(d.state() == DriveState::kOperationEnabled);
    CHECK(cycles <= 8);
    for (cycles = 0; cycles < 20 && d.state() != DriveState::kSwitchOnDisabled; ++cycles) {
      cw = next_controlword(d.state(), DriveTarget::kDisabled, cw, false);
      (void)d.apply(cw);
      (void)d.step();
    }
    CHECK(d.state() == DriveState::kSwitchOnDisabled);
  }
}

TEST(Cia402Master, NoFaultResetUnlessAllowedAndTheEdgeIsCleared) {
  CHECK_EQUAL(controlword::kDisableVoltage, next_controlword(DriveState::kFault, DriveTarget::kOperationEnabled, 0, false));
  CHECK_EQUAL(controlword::kFaultReset, next_controlword(DriveState::kFault, DriveTarget::kOperationEnabled, 0, true));
  CHECK_EQUAL(0, next_controlword(DriveState::kFault, DriveTarget::kOperationEnabled, 0x80, true));
  CHECK_EQUAL(controlword::kQuickStop, next_controlword(DriveState::kOperationEnabled, DriveTarget::kDisabled, 0x0F, false));
  CHECK_EQUAL(controlword::kDisableVoltage, next_controlword(DriveState::kUnknown, DriveTarget::kOperationEnabled, 0, true));
}

TEST_GROUP(Cia402Scaling){};

TEST(Cia402Scaling, RoundTripsAndClipping) {
  coop::test::Rng rng(402);
  for (std::size_t j = 0; j < kDrives; ++j) {
    JointScaling s = lwr4_scaling(j);
    CHECK(ok(validate(s)));
    s.direction = j % 2 ? -1 : 1;
    s.position_offset_rad = 0.1 * double(j);
    for (int k = 0; k < 200; ++k) {
      const std::int32_t inc = std::int32_t(rng.uniform(-5e6, 5e6));
      std::int32_t back = 0;
      CHECK(ok(position_increments(s, position_rad(s, inc), back)));
      CHECK_EQUAL(inc, back);
      CHECK(ok(velocity_increments(s, velocity_radps(s, inc), back)));
      CHECK_EQUAL(inc, back);
      const double q = rng.uniform(-3.0, 3.0);
      CHECK(ok(position_increments(s, q, back)));
      DOUBLES_EQUAL(q, position_rad(s, back), 0.5 / s.increments_per_rad + 1e-15);
      const std::int16_t pm = std::int16_t(rng.uniform(-1000, 1000));
      std::int16_t pm_back = 0;
      CHECK(ok(torque_permille(s, torque_Nm(s, pm), pm_back)));
      CHECK_EQUAL(pm, pm_back);
      const double tau = rng.uniform(-s.torque_limit_Nm, s.torque_limit_Nm);
      const Status st = torque_permille(s, tau, pm_back);
      CHECK(ok(st) || st == Status::kSaturated);
      DOUBLES_EQUAL(tau, torque_Nm(s, pm_back), 0.5e-3 * s.rated_torque_Nm + 1e-12);
    }
    std::int16_t pm = 0;
    CHECK(torque_permille(s, 1e6, pm) == Status::kSaturated);
    CHECK(std::fabs(torque_Nm(s, pm)) <= s.torque_limit_Nm);
    CHECK(torque_permille(s, NAN, pm) == Status::kNonFinite);
    CHECK_EQUAL(0, pm);
  }
  // A limit that is not a whole per-mille of the rated torque never rounds above the limit.
  JointScaling s;
  s.rated_torque_Nm = 176.0;
  s.torque_limit_Nm = 100.0;  // 568.18 per-mille
  std::int16_t pm = 0;
  CHECK(torque_permille(s, 99.99, pm) == Status::kOk || pm <= 568);
  CHECK(torque_permille(s, 100.5, pm) == Status::kSaturated);
  CHECK_EQUAL(568, pm);
  CHECK(torque_Nm(s, pm) <= 100.0);
  std::int32_t inc = 0;
  CHECK(position_increments(s, 1e9, inc) == Status::kSaturated);
  CHECK(position_increments(s, INFINITY, inc) == Status::kNonFinite);
}

TEST(Cia402Scaling, ValidateRejectsBadConfigurations) {
  JointScaling s;
  s.increments_per_rad = 0;
  CHECK(validate(s) == Status::kInvalidArgument);
  s = JointScaling{};
  s.rated_torque_Nm = NAN;
  CHECK(validate(s) == Status::kInvalidArgument);
  s = JointScaling{};
  s.direction = 0;
  CHECK(validate(s) == Status::kInvalidArgument);
  s = JointScaling{};
  s.torque_limit_Nm = 40.0 * s.rated_torque_Nm;  // beyond i16 per-mille
  CHECK(validate(s) == Status::kInvalidArgument);
}

TEST_GROUP(Cia402Pdo){};

TEST(Cia402Pdo, LittleEndianLayoutRoundTrips) {
  RxPdo rx{0x000F, -1234, 10};
  std::uint8_t b[kTxPdoBytes] = {};
  pack(rx, b);
  const std::uint8_t expect_rx[5] = {0x0F, 0x00, 0x2E, 0xFB, 0x0A};
  MEMCMP_EQUAL(expect_rx, b, 5);
  RxPdo rx2;
  unpack(b, rx2);
  CHECK(rx2.controlword == rx.controlword && rx2.target_torque == rx.target_torque && rx2.mode == rx.mode);
  TxPdo tx{0x0237, -100000, -500, 123456, 10};
  pack(tx, b);
  CHECK_EQUAL(0x37, b[0]);
  CHECK_EQUAL(0x02, b[1]);
  CHECK_EQUAL(0x60, b[2]);  // -100000 = 0xFFFE7960
  CHECK_EQUAL(0xFF, b[5]);
  TxPdo tx2;
  unpack(b, tx2);
  CHECK(tx2.statusword == tx.statusword && tx2.position == tx.position && tx2.torque == tx.torque &&
        tx2.velocity == tx.velocity && tx2.mode_display == tx.mode_display);
}

// ---- The robot port over an in-memory link of 14 devices ------------------------------------------

namespace {

class MemoryLink final : public ProcessDataLink {
 public:
  DriveDevice dev[kDrives];
  RxPdo last_out[kDrives];
  bool drop[kDrives] = {};
  bool emcy[kDrives] = {};
  std::int64_t first_enabled_cycle[kDrives];
  std::int64_t cycle = 0;
  int max_abs_torque[kDrives] = {};
  bool torque_while_not_enabled = false;

  MemoryLink() {
    for (std::size_t i = 0; i < kDrives; ++i) first_enabled_cycle[i] = -1;
  }
  Status start() noexcept override {
    for (auto& d : dev) d.power_on();
    return Status::kOk;
  }
  Status receive_inputs(ProcessImage& image, LinkReport& report) noexcept override {
    for (std::size_t i = 0; i < kDrives; ++i) {
      (void)dev[i].apply(last_out[i].controlword);
      dev[i].set_mode(last_out[i].mode);
      (void)dev[i].step();
      if (dev[i].state() == DriveState::kOperationEnabled && first_enabled_cycle[i] < 0) first_enabled_cycle[i] = cycle;
      if (drop[i]) continue;
      image.in[i].statusword = dev[i].statusword();
      image.in[i].mode_display = dev[i].mode_display();
      image.in[i].position = std::int32_t(1000 * i);
      report.fresh[i] = true;
      report.drive_fault[i] = emcy[i];
    }
    ++cycle;
    return Status::kOk;
  }
  Status send_outputs(const ProcessImage& image) noexcept override {
    for (std::size_t i = 0; i < kDrives; ++i) {
      last_out[i] = image.out[i];
      const int t = std::abs(int(image.out[i].target_torque));
      if (t > max_abs_torque[i]) max_abs_torque[i] = t;
      if (t != 0 && !dev[i].torque_enabled()) torque_while_not_enabled = true;
    }
    return Status::kOk;
  }
};

/// Run cycles with command c until the port is operational (bounded).
int bring_up(Cia402RobotPort& port, const RobotCommand& c) {
  RobotState s;
  for (int k = 0; k < 500; ++k) {
    (void)port.read(s);
    if (port.phase() == PortPhase::kOperational) {
      CHECK(s.commanding());
      return k;
    }
    CHECK(s.arm[0].status == ArmStatus::kMonitoring);
    const Status w = port.write(c);
    CHECK(w == Status::kNotReady);
  }
  FAIL("bring-up did not finish");
  return -1;
}

}  // namespace

TEST_GROUP(Cia402Port) {
  MemoryLink link;
  Cia402PortConfig config = lwr4_config();
};

TEST(Cia402Port, BringUpEnablesInOrderAndRefusesTorqueUntilAllAreEnabled) {
  Cia402RobotPort port(link, config);
  RobotState s;
  CHECK(port.read(s) == Status::kWrongState);  // not started
  CHECK(port.write(RobotCommand{}) == Status::kWrongState);
  CHECK(ok(port.start()));
  RobotCommand c;
  c.tau.setConstant(5.0);
  const int cycles = bring_up(port, c);
  CHECK(cycles > 14 && cycles < 200);
  for (std::size_t i = 1; i < kDrives; ++i) CHECK(link.first_enabled_cycle[i] > link.first_enabled_cycle[i - 1]);
  CHECK_FALSE(link.torque_while_not_enabled);
  CHECK(ok(port.write(c)));
  for (std::size_t i = 0; i < kDrives; ++i) CHECK(link.last_out[i].target_torque != 0);
  // Measurements are scaled: drive i reports 1000 i increments.
  CHECK(ok(port.read(s)));
  DOUBLES_EQUAL(1000.0 * 8 / config.scaling[8].increments_per_rad, s.arm[1].q(1), 1e-12);
}

TEST(Cia402Port, DriveFaultReachesTheSafeStateInOneCycleAndNeedsReenable) {
  Cia402RobotPort port(link, config);
  CHECK(ok(port.start()));
  RobotCommand c;
  c.tau.setConstant(3.0);
  bring_up(port, c);
  CHECK(ok(port.write(c)));
  RobotState s;
  CHECK(ok(port.read(s)));
  CHECK(ok(port.write(c)));
  link.dev[9].raise_fault(0x2310);
  CHECK(port.read(s) == Status::kWrongState);
  CHECK(port.safe_reason() == SafeReason::kDriveFault);
  CHECK_EQUAL(9u, port.safe_drive());
  CHECK(s.arm[0].status == ArmStatus::kFault && s.arm[1].status == ArmStatus::kFault);
  CHECK(port.write(c) == Status::kWrongState);
  for (std::size_t i = 0; i < kDrives; ++i) CHECK_EQUAL(0, link.last_out[i].target_torque);
  CHECK_EQUAL(controlword::kQuickStop, link.last_out[0].controlword);
  // The others quick-stop and end in switch on disabled; the faulted one stays in fault.
  for (int k = 0; k < 5; ++k) {
    (void)port.read(s);
    (void)port.write(c);
  }
  CHECK(link.dev[0].state() == DriveState::kSwitchOnDisabled);
  CHECK(link.dev[9].state() == DriveState::kFault);
  // Explicit re-enable: the fault is reset and the bring-up runs again.
  CHECK(ok(port.reenable()));
  bring_up(port, c);
  CHECK(link.dev[9].state() == DriveState::kOperationEnabled);
}

TEST(Cia402Port, QuickStopEmcyAndLostInputsReachTheSafeState) {
  {
    Cia402RobotPort port(link, config);
    CHECK(ok(port.start()));
    RobotCommand c;
    bring_up(port, c);
    CHECK(ok(port.write(c)));
    link.dev[3].set_mode(mode::kCyclicSyncTorque);
    (void)link.dev[3].apply(controlword::kQuickStop);  // the drive's own quick stop input
    link.last_out[3].controlword = controlword::kQuickStop;
    RobotState s;
    CHECK(port.read(s) == Status::kWrongState);
    CHECK(port.safe_reason() == SafeReason::kQuickStop);
  }
  {
    MemoryLink l2;
    Cia402RobotPort port(l2, config);
    CHECK(ok(port.start()));
    RobotCommand c;
    bring_up(port, c);
    CHECK(ok(port.write(c)));
    l2.emcy[12] = true;
    RobotState s;
    CHECK(port.read(s) == Status::kWrongState);
    CHECK(port.safe_reason() == SafeReason::kLinkFault);
    CHECK_EQUAL(12u, port.safe_drive());
  }
  {
    MemoryLink l3;
    config.max_missed_inputs = 4;
    Cia402RobotPort port(l3, config);
    CHECK(ok(port.start()));
    RobotCommand c;
    bring_up(port, c);
    CHECK(ok(port.write(c)));
    l3.drop[5] = true;
    RobotState s;
    for (int k = 0; k < 4; ++k) {
      CHECK(ok(port.read(s)));
      CHECK(s.arm[0].status == ArmStatus::kOffline);  // values held, not fresh
      CHECK(s.arm[1].status == ArmStatus::kCommanding);
      CHECK(ok(port.write(c)));
    }
    CHECK(port.read(s) == Status::kWrongState);  // the 5th cycle without inputs
    CHECK(port.safe_reason() == SafeReason::kLostInputs);
    CHECK_EQUAL(5u, port.safe_drive());
  }
}

TEST(Cia402Port, NonFiniteIsRejectedSaturationClipsMissedCommandsFault) {
  config.max_missed_commands = 3;
  Cia402RobotPort port(link, config);
  CHECK(ok(port.start()));
  RobotCommand c;
  bring_up(port, c);
  c.tau.setConstant(1e4);
  CHECK(port.write(c) == Status::kSaturated);
  for (std::size_t i = 0; i < kDrives; ++i) {
    CHECK_EQUAL(1000, link.last_out[i].target_torque);  // rated = limit
  }
  RobotState s;
  CHECK(ok(port.read(s)));
  c.tau.setConstant(1.0);
  c.tau(4) = NAN;
  CHECK(port.write(c) == Status::kNonFinite);
  CHECK_EQUAL(1000, link.last_out[0].target_torque);  // nothing of it applied
  for (int k = 0; k < 3; ++k) CHECK(ok(port.read(s)));  // 1 + 2 more missed: held
  CHECK_EQUAL(3u, s.missed_cycles);
  CHECK(port.read(s) == Status::kWrongState);
  CHECK(port.safe_reason() == SafeReason::kMissedCommands);
  for (std::size_t i = 0; i < kDrives; ++i) CHECK(link.max_abs_torque[i] <= 1000);
}

TEST(Cia402Port, BringUpTimeoutAndBadConfig) {
  config.bringup_timeout_cycles = 10;
  Cia402RobotPort port(link, config);
  CHECK(ok(port.start()));
  link.drop[13] = true;  // never answers: the reset phase cannot finish
  config.reset_timeout_cycles = 5;
  Cia402RobotPort port2(link, config);
  CHECK(ok(port2.start()));
  RobotState s;
  RobotCommand c;
  int k = 0;
  for (; k < 50 && port2.phase() != PortPhase::kSafe; ++k) {
    (void)port2.read(s);
    (void)port2.write(c);
  }
  CHECK(port2.safe_reason() == SafeReason::kLostInputs);
  CHECK_EQUAL(13u, port2.safe_drive());
  config.scaling[2].direction = 3;
  Cia402RobotPort port3(link, config);
  CHECK(port3.start() == Status::kInvalidArgument);
  STRCMP_EQUAL("lost inputs", to_string(SafeReason::kLostInputs));
}
