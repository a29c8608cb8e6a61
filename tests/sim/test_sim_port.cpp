// The simulation robot port's cycle contract (docs/robot-port.md) over a recording fake plant, and the
// POSIX periodic clock's bookkeeping (not its speed: no timing thresholds here).
#include <cmath>

#include "coop/hal/sim/sim_robot_port.hpp"
#include "coop/platform/posix/periodic_clock.hpp"
#include "test_helpers.hpp"

using namespace coop;
using namespace coop::hal;
using namespace coop::hal::sim;

namespace {

/// Integrates q' = tau (a unit "motor" per joint) and records every applied torque.
class FakePlant final : public Plant {
 public:
  Status reset(const Vec14& q) noexcept override {
    state_ = PlantState{};
    state_.q = q;
    return Status::kOk;
  }
  Status set_plate_force(const PlateForce&) noexcept override { return Status::kOk; }
  Status step(const Vec14& tau) noexcept override {
    last_tau = tau;
    ++steps;
    state_.qd = tau;
    state_.q += 0.001 * tau;
    state_.tau_motor = tau;
    ++state_.steps;
    state_.time_s = double(state_.steps) * 0.001;
    return Status::kOk;
  }
  const PlantState& state() const noexcept override { return state_; }
  const char* name() const noexcept override { return "fake"; }
  Vec14 last_tau = Vec14::Zero();
  int steps = 0;

 private:
  PlantState state_{};
};

}  // namespace

TEST_GROUP(SimRobotPort) {
  FakePlant plant;
  SimPortConfig config;
  void setup() override { (void)plant.reset(Vec14::Zero()); }
};

TEST(SimRobotPort, OneReadOneWritePerCycleAdvancesOnePeriod) {
  SimRobotPort port(plant, config);
  RobotState s;
  RobotCommand c;
  c.tau.setConstant(1.0);
  for (int k = 0; k < 5; ++k) {
    CHECK(ok(port.read(s)));
    CHECK_EQUAL(std::uint64_t(k), s.cycle);
    DOUBLES_EQUAL(0.001 * k, s.time_s, 1e-12);
    CHECK(s.commanding());
    CHECK(ok(port.write(c)));
  }
  CHECK_EQUAL(5, plant.steps);
  CHECK_EQUAL(0u, s.missed_cycles);
  // write() twice in one cycle is refused.
  CHECK(port.write(c) == Status::kWrongState);
  CHECK_EQUAL(5, plant.steps);
}

TEST(SimRobotPort, ClipsToTheTorqueLimitAndRejectsNonFinite) {
  SimRobotPort port(plant, config);
  RobotState s;
  RobotCommand c;
  CHECK(ok(port.read(s)));
  c.tau.setConstant(1000.0);
  CHECK(port.write(c) == Status::kSaturated);
  COOP_CHECK_NEAR_MAT(config.tau_max, plant.last_tau, 0.0);
  CHECK(ok(port.read(s)));
  c.tau.setConstant(2.0);
  c.tau(3) = NAN;
  CHECK(port.write(c) == Status::kNonFinite);
  CHECK_EQUAL(1, plant.steps);  // nothing of it applied
  // The next read counts the cycle as missed and holds the last valid (clipped) command.
  CHECK(ok(port.read(s)));
  CHECK_EQUAL(1u, s.missed_cycles);
  CHECK_EQUAL(2, plant.steps);
  COOP_CHECK_NEAR_MAT(config.tau_max, plant.last_tau, 0.0);
}

TEST(SimRobotPort, TooManyMissedCyclesFaultAndNeedReenable) {
  config.max_missed_cycles = 3;
  SimRobotPort port(plant, config);
  RobotState s;
  RobotCommand c;
  c.tau.setConstant(0.5);
  CHECK(ok(port.read(s)));
  CHECK(ok(port.write(c)));
  CHECK(ok(port.read(s)));
  for (int k = 0; k < 3; ++k) CHECK(ok(port.read(s)));  // 3 missed: still holding
  COOP_CHECK_NEAR_MAT(c.tau, plant.last_tau, 0.0);
  CHECK(port.read(s) == Status::kWrongState);  // the 4th: fault, brakes (no motor torque)
  CHECK(s.arm[0].status == ArmStatus::kFault && s.arm[1].status == ArmStatus::kFault);
  CHECK(port.write(c) == Status::kWrongState);
  CHECK(port.reenable() == Status::kWrongState);  // only between write() and read()
  port.restart();
  CHECK(ok(port.reenable()));
  CHECK(ok(port.read(s)));
  CHECK(s.commanding());
  CHECK(ok(port.write(c)));
}

TEST(SimRobotPort, ReportsTorquesAndStatusText) {
  SimRobotPort port(plant, config);
  RobotState s;
  CHECK(ok(port.read(s)));
  CHECK(s.arm[0].has_tau_measured && s.arm[0].has_tau_external);
  STRCMP_EQUAL("commanding", to_string(ArmStatus::kCommanding));
  STRCMP_EQUAL("fault", to_string(ArmStatus::kFault));
}

TEST_GROUP(PeriodicClock){};

TEST(PeriodicClock, CountsCyclesAndKeepsAbsoluteDeadlines) {
  coop::posix::PeriodicClock clock;
  CHECK(!clock.start(0));
  CHECK(clock.start(1'000'000));
  const std::int64_t t0 = coop::posix::PeriodicClock::now_ns();
  for (int k = 0; k < 20; ++k) clock.wait_next_cycle();
  const std::int64_t elapsed = coop::posix::PeriodicClock::now_ns() - t0;
  CHECK_EQUAL(20u, clock.stats().cycles);
  CHECK(clock.stats().worst_lateness_ns >= 0);  // never woken before a deadline
  CHECK(elapsed >= 19'000'000);                  // absolute deadlines: at least 20 periods from start
  // A stall of 5 periods counts the skipped deadlines as late cycles.
  const std::uint64_t late_before = clock.stats().late_cycles;
  const std::int64_t stall_until = coop::posix::PeriodicClock::now_ns() + 5'000'000;
  while (coop::posix::PeriodicClock::now_ns() < stall_until) {
  }
  clock.wait_next_cycle();
  CHECK(clock.stats().late_cycles >= late_before + 4);
  // Real-time requests never fail hard (EPERM in unprivileged containers is reported, not fatal).
  const coop::posix::RealTimeSetup rt = coop::posix::enter_real_time({});
  CHECK(rt.sched_fifo || rt.fifo_error != 0);
  CHECK(rt.memory_locked || rt.mlock_error != 0);
}
