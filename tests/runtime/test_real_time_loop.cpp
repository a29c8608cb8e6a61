// The 1 kHz loop of a host program (coop/hal/posix/real_time_loop.hpp), in real time on the model plant
// through the simulation port: commands applied between cycles and answered in order, a record per cycle,
// the learning in its own thread, and no allocation on the loop's thread.
#include <CppUTest/TestHarness.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <sched.h>
#include <string>
#include <thread>

#include "coop/hal/posix/real_time_loop.hpp"
#include "coop/hal/sim/model_plant.hpp"
#include "coop/hal/sim/scene.hpp"
#include "coop/hal/sim/sim_robot_port.hpp"

using namespace coop;
using namespace coop::hal;
using namespace coop::hal::posix;

// Every allocation on a thread that marked itself is counted: malloc, calloc and realloc are interposed here
// and forward to glibc's (operator new ends in malloc). Not in the sanitizer builds, whose runtimes own malloc.
namespace {
thread_local bool t_counting = false;
std::atomic<long> g_counted_allocations{0};
void mark_this_thread() { t_counting = true; }
[[maybe_unused]] void count() {  // unused in the sanitizer builds (no interposed malloc)
  if (t_counting) g_counted_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kAllocationsCounted = false;
#else
constexpr bool kAllocationsCounted = true;
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
}
#endif

namespace {

struct World {
  sim::SceneParams scene = sim::default_scene();
  sim::ModelPlant plant;
  std::unique_ptr<sim::SimRobotPort> port;
  std::unique_ptr<Controller> controller = std::make_unique<Controller>();
  World() {
    CHECK(ok(plant.configure(scene)));
    Vec14 q;
    q << scene.model.q_home[0], scene.model.q_home[1];
    CHECK(ok(plant.reset(q)));
    port = std::make_unique<sim::SimRobotPort>(plant, sim::SimPortConfig{});
    CHECK(ok(controller->init(scene.model, ControllerParams{})));
  }
};

LoopConfig quiet_config() {
  LoopConfig c;
  c.real_time.fifo_priority = 0;  // no privileges needed: the test runs anywhere
  c.real_time.lock_memory = false;
  c.on_thread_start = &mark_this_thread;
  return c;
}

/// The answer to the next command, waiting up to `ms` milliseconds.
LoopAnswer next_answer(RealTimeLoop& loop, int ms = 1000) {
  LoopAnswer a;
  for (int i = 0; i < ms; ++i) {
    if (loop.answer(a)) return a;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  FAIL("no answer in time");
  return a;
}

/// The simulation port with an arm stop on demand: while `stopped`, both arms read as ArmStatus::kFault;
/// reenable() ends it unless `stays_stopped` (a robot that does not come back).
class StoppablePort final : public RobotPort {
 public:
  explicit StoppablePort(sim::SimRobotPort& inner) noexcept : inner_(inner) {}
  std::atomic<bool> stopped{false}, stays_stopped{false};
  std::atomic<int> reenables{0}, reenables_in_open_cycle{0};

  Status read(RobotState& state) noexcept override {
    cycle_open_ = true;
    const Status s = inner_.read(state);
    if (stopped.load())
      for (ArmMeasurement& a : state.arm) a.status = ArmStatus::kFault;
    return s;
  }
  Status write(const RobotCommand& command) noexcept override {
    cycle_open_ = false;
    return inner_.write(command);
  }
  Status reenable() noexcept override {
    if (cycle_open_) reenables_in_open_cycle.fetch_add(1);
    reenables.fetch_add(1);
    if (!stays_stopped.load()) stopped.store(false);
    return Status::kOk;
  }
  std::atomic<int> stop_requests{0}, stop_requests_in_open_cycle{0};
  Status request_stop() noexcept override {
    if (cycle_open_) stop_requests_in_open_cycle.fetch_add(1);
    stop_requests.fetch_add(1);
    return inner_.request_stop();
  }

 private:
  sim::SimRobotPort& inner_;
  bool cycle_open_ = false;
};

/// Wait (up to 2 s) until a record shows `state`; its last error in `last_error`.
bool wait_for_state(RealTimeLoop& loop, ControllerState state, Status* last_error = nullptr) {
  TickRecord r;
  for (int i = 0; i < 2000; ++i) {
    while (loop.record(r))
      if (r.state == state) {
        if (last_error != nullptr) *last_error = r.last_error;
        return true;
      }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

}  // namespace

TEST_GROUP(RealTimeLoop){};

TEST(RealTimeLoop, CommandsAreAnsweredInOrderEveryCycleIsRecordedAndTheLoopNeverAllocates) {
  if (kAllocationsCounted) {  // the counter sees an allocation on a marked thread
    g_counted_allocations.store(0);
    t_counting = true;
    const std::string text(1000, 'x');
    t_counting = false;
    CHECK_EQUAL(1000u, text.size());
    CHECK(g_counted_allocations.load() >= 1);
  }
  World w;
  RealTimeLoop loop(*w.port, *w.controller);
  std::string why;
  g_counted_allocations.store(0);
  CHECK(loop.start(quiet_config(), why));
  CHECK(loop.running());
  std::uint64_t records = 0, last_cycle = 0, gaps = 0;
  auto drain = [&] {
    TickRecord r;
    while (loop.record(r)) {
      if (records > 0 && r.cycle != last_cycle + 1) ++gaps;
      last_cycle = r.cycle;
      ++records;
    }
  };
  auto run_for = [&](int ms) {
    for (int i = 0; i < ms; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      drain();
    }
  };
  run_for(200);  // Idle: the arms held by gravity compensation
  CHECK(loop.post(LoopCommand::kStartRepetition));  // no skill yet: refused with the reason
  CHECK(loop.post(LoopCommand::kStartDemonstration));
  LoopAnswer a = next_answer(loop);
  CHECK(a.command == LoopCommand::kStartRepetition);
  CHECK(a.status == Status::kWrongState);
  CHECK(a.state_before == ControllerState::kIdle);
  a = next_answer(loop);
  CHECK(a.command == LoopCommand::kStartDemonstration);
  CHECK(ok(a.status));
  // the answer carries the arms' links of the cycle it was applied in (a demonstration starts on commanding arms)
  CHECK(a.arm[0] == ArmStatus::kCommanding && a.arm[1] == ArmStatus::kCommanding);
  run_for(500);
  CHECK(loop.post(LoopCommand::kStopDemonstration));
  a = next_answer(loop);
  CHECK(ok(a.status));
  CHECK(a.state_before == ControllerState::kDemonstrating);
  // the learning thread encodes the demonstration while the loop keeps its period
  TickRecord r;
  bool ready = false;
  for (int i = 0; i < 10000 && !ready; ++i) {  // at most 10 s (the sanitizer builds are slow)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    while (loop.record(r)) {
      if (records > 0 && r.cycle != last_cycle + 1) ++gaps;
      last_cycle = r.cycle;
      ++records;
      ready = ready || r.state == ControllerState::kReady || r.state == ControllerState::kIdle;
    }
  }
  CHECK(loop.post(LoopCommand::kClearFault));  // not faulted: refused
  a = next_answer(loop);
  CHECK(a.status == Status::kWrongState);
  loop.stop();
  drain();
  CHECK_FALSE(loop.running());
  CHECK(ready);  // encoding ended (Ready with the skill, or Idle when the standing demonstration was refused)
  const LoopStats s = loop.stats();
  CHECK(s.cycles > 0);
  CHECK_EQUAL(s.cycles, records + s.dropped_records);
  if (s.dropped_records == 0) CHECK_EQUAL(0u, gaps);  // consecutive cycles; gaps only where records were dropped
  CHECK_EQUAL(0u, s.dropped_answers);
  CHECK(s.worst_work_ns > 0);
  if (kAllocationsCounted) CHECK_EQUAL(0, g_counted_allocations.load());  // the loop's thread never allocated
}

TEST(RealTimeLoop, ARealTimeSetupTheSystemRefusesStopsTheStartWithItsReason) {
  World w;
  RealTimeLoop loop(*w.port, *w.controller);
  LoopConfig c = quiet_config();
  c.real_time.cpu = CPU_SETSIZE + 5;  // no such CPU
  std::string why;
  CHECK_FALSE(loop.start(c, why));
  CHECK_FALSE(loop.running());
  CHECK(why.find("real-time setup is incomplete") != std::string::npos);
  CHECK(why.find("CPU") != std::string::npos);
  // the same without the requirement: it runs and says what it did not get
  c.require_real_time = false;
  CHECK(loop.start(c, why));
  CHECK_FALSE(loop.setup().cpu_pinned);
  for (int i = 0; i < 5000 && loop.stats().cycles < 5; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  loop.stop();
  CHECK(loop.stats().cycles >= 5);
}

TEST(RealTimeLoop, ClearReenablesAStoppedPortBetweenCyclesThenClearsTheControllersFault) {
  World w;
  StoppablePort port(*w.port);
  RealTimeLoop loop(port, *w.controller);
  std::string why;
  g_counted_allocations.store(0);
  CHECK(loop.start(quiet_config(), why));
  CHECK(wait_for_state(loop, ControllerState::kIdle));
  port.stopped.store(true);  // the arms stop (brakes, a lost link): the controller faults and says why
  Status last_error = Status::kOk;
  CHECK(wait_for_state(loop, ControllerState::kFaulted, &last_error));
  CHECK(last_error == Status::kArmStopped);

  // an arm that stays stopped: the port is re-enabled once, the fault stays, the answer says so after 1 s
  port.stays_stopped.store(true);
  CHECK(loop.post(LoopCommand::kClearFault));
  LoopAnswer a = next_answer(loop, 3000);
  CHECK(a.command == LoopCommand::kClearFault);
  CHECK(a.status == Status::kNotReady);
  CHECK(a.state_before == ControllerState::kFaulted);
  CHECK_EQUAL(1, port.reenables.load());
  CHECK(w.controller->state() == ControllerState::kFaulted);

  // the arms come back with the re-enable: the controller leaves Faulted (Idle: no skill yet)
  port.stays_stopped.store(false);
  CHECK(loop.post(LoopCommand::kClearFault));
  a = next_answer(loop);
  CHECK(ok(a.status));
  CHECK_EQUAL(2, port.reenables.load());
  CHECK_EQUAL(0, port.reenables_in_open_cycle.load());  // always between a write and the next read
  CHECK(wait_for_state(loop, ControllerState::kIdle));
  CHECK(loop.post(LoopCommand::kClearFault));  // nothing to clear any more
  a = next_answer(loop);
  CHECK(a.status == Status::kWrongState);
  CHECK_EQUAL(2, port.reenables.load());
  loop.stop();
  if (kAllocationsCounted) CHECK_EQUAL(0, g_counted_allocations.load());
}

TEST(RealTimeLoop, StopRobotAsksThePortBetweenCyclesAndIsAnsweredWhenTheRobotConfirms) {
  World w;
  StoppablePort port(*w.port);
  RealTimeLoop loop(port, *w.controller);
  std::string why;
  CHECK(loop.start(quiet_config(), why));
  CHECK(wait_for_state(loop, ControllerState::kIdle));
  CHECK(loop.post(LoopCommand::kStopRobot));
  const LoopAnswer a = next_answer(loop);
  CHECK(a.command == LoopCommand::kStopRobot);
  CHECK(ok(a.status));  // the simulation's brakes: confirmed at once
  CHECK_EQUAL(1, port.stop_requests.load());
  CHECK_EQUAL(0, port.stop_requests_in_open_cycle.load());
  TickRecord r;
  bool braked = false;  // the arms read as stopped (the simulation's brakes) from the next cycle
  for (int i = 0; i < 1000 && !braked; ++i) {
    while (loop.record(r)) braked = braked || (r.arm[0] == ArmStatus::kFault && r.arm[1] == ArmStatus::kFault);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  CHECK(braked);
  loop.stop();
}
