// coop-board: the whole controller of Algorithm 1 on the Cortex-M7 board (mps2-an500 under QEMU), driven by
// a 1 kHz SysTick interrupt, against the model-based plant and the scripted co-worker (scenario.hpp), in
// static memory. Reports over semihosting:
//   - the trace lines of the scenario (compared with the host by compare_host_board.sh),
//   - per tick the executed instructions of Controller::tick (QEMU -icount shift=0: a SysTick count is 40
//     instructions), as median / worst / worst position, and apart from them the background units of the
//     learning (Controller::background_step, one before each tick while learning is pending), checked
//     against the budgets of the board's profile (coop/platform/profile.h); the learning's total
//     instructions and its completion time after each job; a checksum of every count (identical runs give
//     identical checksums),
//   - the whole cycle (simulated robot and person included) against the 1 ms period, overruns,
//   - the painted-stack high-water mark and the guard band.
// Ends with "coop-board: PASS" and exit code 0, or FAIL and 1 (a fault exits with 128 + n).
#include <cstdint>

#include "coop/config.hpp"
#include "coop/platform/board.h"
#include "coop/platform/console.h"
#include "coop/platform/profile.h"
#include "coop/platform/text.hpp"
#include "scenario.hpp"

namespace {

using coop::platform::Text;

/// QEMU -icount shift=0: 1 instruction = 1 ns of virtual time; SysTick counts the 25 MHz core clock.
constexpr std::uint32_t kInstructionsPerCount = 1000000000u / COOP_BOARD_CORE_CLOCK_HZ;
/// Histogram bins of one count each: exact medians up to kBins counts (kBins x 40 = 82k instructions;
/// longer ticks are counted apart, and the worst is kept exactly).
constexpr std::uint32_t kBins = 2048;

/// Statistics of one class of ticks, in SysTick counts.
struct TickStats {
  const char* name;
  std::uint32_t shift;  // histogram bin = counts >> shift
  std::uint16_t histogram[kBins];
  std::uint32_t n;
  std::uint32_t overflow;  // ticks beyond the histogram
  std::uint32_t worst;
  std::uint32_t worst_tick;
  std::uint8_t worst_state;
  std::uint64_t sum;

  void add(std::uint32_t counts, std::uint32_t tick, coop::ControllerState state) noexcept {
    const std::uint32_t bin = counts >> shift;
    if (bin < kBins) {
      if (histogram[bin] < 0xFFFFu) ++histogram[bin];
    } else {
      ++overflow;
    }
    ++n;
    sum += counts;
    if (counts > worst || n == 1) {
      worst = counts;
      worst_tick = tick;
      worst_state = static_cast<std::uint8_t>(state);
    }
  }
  /// Lower median in counts, to the bin width (kBins << shift when it lies beyond the histogram).
  [[nodiscard]] std::uint32_t median() const noexcept {
    const std::uint32_t half = (n + 1) / 2;
    std::uint32_t seen = 0;
    for (std::uint32_t b = 0; b < kBins; ++b) {
      seen += histogram[b];
      if (seen >= half) return b << shift;
    }
    return kBins << shift;
  }
};

TickStats g_control COOP_DTCM_BSS(coop_board_control_stats);
TickStats g_encode COOP_DTCM_BSS(coop_board_encode_stats);
/// Worst control tick per controller state (counts) and where.
constexpr std::size_t kStates = 8;
std::uint32_t g_state_worst[kStates] COOP_DTCM_BSS(coop_board_state_worst);
std::uint32_t g_state_worst_tick[kStates] COOP_DTCM_BSS(coop_board_state_worst_tick);
std::uint32_t g_state_ticks[kStates] COOP_DTCM_BSS(coop_board_state_ticks);
std::uint32_t g_cycle_worst COOP_DTCM_BSS(coop_board_cycle_worst);
std::uint32_t g_cycle_worst_tick COOP_DTCM_BSS(coop_board_cycle_worst_tick);
std::uint32_t g_overruns COOP_DTCM_BSS(coop_board_overruns);
std::uint32_t g_checksum COOP_DTCM_BSS(coop_board_checksum);
std::uint32_t g_unit_checksum COOP_DTCM_BSS(coop_board_unit_checksum);
bool g_job_active COOP_DTCM_BSS(coop_board_job_active);
std::uint32_t g_job_start_tick COOP_DTCM_BSS(coop_board_job_start_tick);
std::uint64_t g_job_counts COOP_DTCM_BSS(coop_board_job_counts);
std::uint32_t g_job_units_before COOP_DTCM_BSS(coop_board_job_units_before);

void fnv1a(std::uint32_t& sum, std::uint32_t v) noexcept {
  if (sum == 0) sum = 2166136261u;
  for (int i = 0; i < 4; ++i) {
    sum ^= (v >> (8 * i)) & 0xFFu;
    sum *= 16777619u;
  }
}

/// Print the stack high-water mark of the step just done, then paint the stack again below the current
/// frame so the next step is measured on its own (start-up only).
void stack_probe(const char* step) {
  Text<128> line;
  line << "memory stack " << step << ' ' << static_cast<unsigned long>(coop_platform_stack_used()) << " bytes\n";
  line.flush();
  coop_platform_stack_repaint();
}

bool report(const TickStats& s, std::uint32_t budget_instructions) {
  Text<512> line;
  const std::uint32_t median = s.median();
  const bool ok = s.n > 0 && std::uint64_t(s.worst) * kInstructionsPerCount <= budget_instructions;
  line << "timing " << s.name << ": ticks " << static_cast<unsigned long>(s.n) << ", median "
       << static_cast<unsigned long>(median * kInstructionsPerCount) << " instructions (+-"
       << static_cast<unsigned long>((1u << s.shift) * kInstructionsPerCount) << "), mean "
       << static_cast<unsigned long>(s.n ? s.sum * kInstructionsPerCount / s.n : 0) << ", worst "
       << static_cast<unsigned long>(s.worst * kInstructionsPerCount) << " at tick "
       << static_cast<unsigned long>(s.worst_tick) << " ("
       << coop::to_string(static_cast<coop::ControllerState>(s.worst_state)) << "), budget "
       << static_cast<unsigned long>(budget_instructions) << ": " << (ok ? "PASS" : "FAIL") << '\n';
  line.flush();
  return ok;
}

/// One control tick's count into the statistics (all classes, the checksum).
void record_tick(std::uint32_t control, std::uint32_t tick, const coop::ControllerOutput& out) noexcept {
  g_control.add(control, tick, out.state);
  const auto st = static_cast<std::size_t>(out.state) % kStates;
  ++g_state_ticks[st];
  if (control > g_state_worst[st]) {
    g_state_worst[st] = control;
    g_state_worst_tick[st] = tick;
  }
  fnv1a(g_checksum, control);
}

/// One background unit's count (net of any interrupt inside it) into its statistics and the job's sum.
void record_unit(std::uint32_t unit, std::uint32_t tick, const coop::ControllerOutput& out) noexcept {
  g_encode.add(unit, tick, out.state);
  fnv1a(g_unit_checksum, unit);  // its own sum: the ticks' may be updated by an interrupt meanwhile
  if (!g_job_active) {
    g_job_active = true;
    g_job_start_tick = tick;
    g_job_counts = 0;
  }
  g_job_counts += unit;
}

/// The job ended (learning no longer pending): one line with its units, instructions and completion time.
void report_job_if_done(std::uint32_t tick, bool pending) noexcept {
  if (!g_job_active || pending) return;
  g_job_active = false;
  Text<192> line;
  line << "learning job done: " << static_cast<unsigned long>(g_encode.n - g_job_units_before) << " units, "
       << static_cast<unsigned long>(g_job_counts * kInstructionsPerCount) << " instructions, "
       << static_cast<unsigned long>(tick + 1 - g_job_start_tick) << " ms after its first unit\n";
  line.flush();
  g_job_units_before = g_encode.n;
}

void track_cycle(std::uint32_t cycle, std::uint32_t tick) noexcept {
  if (cycle > g_cycle_worst) {
    g_cycle_worst = cycle;
    g_cycle_worst_tick = tick;
  }
}

#ifndef COOP_BOARD_CONTROL_IN_INTERRUPT
/// The simulation's deterministic schedule in thread mode: every period one background unit (while
/// learning is pending) and then the tick, one after the other; the same run as the host's.
void run_in_thread_mode(coop::board::Scenario& sc) noexcept {
  Text<256> line;
  bool running = true;
  (void)coop_board_wait_next_period();  // align to the first period
  while (running) {
    const std::uint64_t t0 = coop_board_timer_now();
    sc.sense();
    const bool pending = sc.controller().learning_pending();
    const std::uint64_t t1 = coop_board_timer_now();
    const std::size_t work = sc.background();
    const std::uint64_t tb = coop_board_timer_now();
    sc.control();
    const std::uint64_t t2 = coop_board_timer_now();
    const std::uint32_t tick = sc.ticks();
    running = sc.actuate();
    const std::uint64_t t3 = coop_board_timer_now();
    const coop::ControllerOutput& out = sc.output();
    record_tick(static_cast<std::uint32_t>(t2 - tb), tick, out);
    if (pending) {
      const auto unit = static_cast<std::uint32_t>(tb - t1);
      record_unit(unit, tick, out);
      line << "unit " << static_cast<unsigned long>(tick) << ' ' << coop::to_string(out.state) << " work "
           << static_cast<unsigned long>(work) << " instructions "
           << static_cast<unsigned long>(unit * kInstructionsPerCount) << '\n';
      line.flush();
    }
    report_job_if_done(tick, out.learning_pending);
    track_cycle(static_cast<std::uint32_t>(t3 - t0), tick);
    if (running) {
      const std::uint32_t began = coop_board_wait_next_period();
      if (began > 1) g_overruns += began - 1;
    }
  }
}
#else
/// Firmware: the control cycle runs in the SysTick interrupt, the learning in thread mode in the time the
/// interrupt leaves, wfi when there is nothing to do.
coop::board::Scenario* g_scenario = nullptr;
volatile bool g_running COOP_DTCM_BSS(coop_board_running);
volatile std::uint32_t g_interrupt_counts COOP_DTCM_BSS(coop_board_interrupt_counts);  // counts spent in it
std::uint32_t g_last_period COOP_DTCM_BSS(coop_board_last_period);

COOP_ITCM_CODE void control_cycle_interrupt() {
  if (!g_running) return;
  coop::board::Scenario& sc = *g_scenario;
  const std::uint32_t period = coop_board_timer_periods();
  if (period - g_last_period > 1u) g_overruns += period - g_last_period - 1u;
  g_last_period = period;
  const std::uint64_t t0 = coop_board_timer_now();
  sc.sense();
  const std::uint64_t t1 = coop_board_timer_now();
  sc.control();
  const std::uint64_t t2 = coop_board_timer_now();
  const std::uint32_t tick = sc.ticks();
  const bool more = sc.actuate();
  const std::uint64_t t3 = coop_board_timer_now();
  record_tick(static_cast<std::uint32_t>(t2 - t1), tick, sc.output());
  track_cycle(static_cast<std::uint32_t>(t3 - t0), tick);
  g_interrupt_counts = g_interrupt_counts + static_cast<std::uint32_t>(coop_board_timer_now() - t0);
  if (!more) g_running = false;
}

void run_control_in_interrupt(coop::board::Scenario& sc) noexcept {
  g_scenario = &sc;
  g_last_period = coop_board_timer_periods();
  g_running = true;
  coop_board_set_period_handler(control_cycle_interrupt);
  while (g_running) {
    if (!sc.controller().learning_pending()) {
      report_job_if_done(sc.ticks(), false);
      coop_board_idle();
      continue;
    }
    const std::uint32_t in_interrupt_before = g_interrupt_counts;
    const std::uint64_t t0 = coop_board_timer_now();
    (void)sc.background();
    const std::uint64_t t1 = coop_board_timer_now();
    const std::uint32_t preempted = g_interrupt_counts - in_interrupt_before;
    record_unit(static_cast<std::uint32_t>(t1 - t0) - preempted, sc.ticks(), sc.output());
  }
  coop_board_set_period_handler(nullptr);
  report_job_if_done(sc.ticks(), false);
}
#endif

}  // namespace

int main() {
  g_control.name = "control tick";
  g_control.shift = 0;  // bins of 40 instructions up to 82k
  g_encode.name = "background unit";
  g_encode.shift = 3;   // bins of 320 instructions up to 655k
  Text<256> line;
  line << "coop-board: Algorithm 1 on the model plant with the scripted co-worker, 1 kHz SysTick loop, "
       << static_cast<unsigned long>(kInstructionsPerCount) << " instructions per SysTick count\n";
  line.flush();

  coop::board::Scenario& sc = coop::board::scenario();
  stack_probe("start-up");
  if (!sc.init(stack_probe)) return 1;
  if (coop_board_timer_start(static_cast<std::uint32_t>(coop::config::kControlRate_Hz)) != 0) {
    coop_platform_write("coop-board: FAIL: timer\n");
    return 1;
  }
#ifdef COOP_BOARD_CONTROL_IN_INTERRUPT
  run_control_in_interrupt(sc);
#else
  run_in_thread_mode(sc);
#endif
  coop_board_timer_stop();
  line << "memory stack after the run " << static_cast<unsigned long>(coop_platform_stack_used()) << " bytes\n";
  line.flush();

  bool ok = !sc.failed() && sc.finish();
  ok = report(g_control, COOP_PROFILE_CONTROL_TICK_BUDGET_INSTRUCTIONS) && ok;
  ok = report(g_encode, COOP_PROFILE_ENCODE_TICK_BUDGET_INSTRUCTIONS) && ok;
  {
    const std::uint32_t median = g_control.median() * kInstructionsPerCount;
    const std::uint32_t worst = g_control.worst * kInstructionsPerCount;
    line << "board control tick: median " << static_cast<unsigned long>(median) << ", worst "
         << static_cast<unsigned long>(worst) << " instructions (worst/median ";
    const std::uint64_t hundredths = median > 0 ? (std::uint64_t(worst) * 100u + median / 2) / median : 0;
    const bool flat = hundredths <= COOP_PROFILE_CONTROL_TICK_MAX_WORST_OVER_MEDIAN_PERCENT;
    line << static_cast<unsigned long>(hundredths / 100) << '.' << static_cast<unsigned long>((hundredths % 100) / 10)
         << static_cast<unsigned long>(hundredths % 10) << ", at most "
         << static_cast<unsigned long>(COOP_PROFILE_CONTROL_TICK_MAX_WORST_OVER_MEDIAN_PERCENT) << " %): "
         << (flat ? "PASS" : "FAIL") << "\n";
    line.flush();
    ok = ok && flat;
  }
  for (std::size_t st = 0; st < kStates; ++st) {
    if (g_state_ticks[st] == 0) continue;
    line << "timing control tick in " << coop::to_string(static_cast<coop::ControllerState>(st)) << ": ticks "
         << static_cast<unsigned long>(g_state_ticks[st]) << ", worst "
         << static_cast<unsigned long>(g_state_worst[st] * kInstructionsPerCount) << " at tick "
         << static_cast<unsigned long>(g_state_worst_tick[st]) << '\n';
    line.flush();
  }
  const std::uint32_t period = coop_board_timer_counts_per_period();
  line << "timing checksum " << static_cast<unsigned long>(g_checksum) << " over "
       << static_cast<unsigned long>(g_control.n) << " ticks, " << static_cast<unsigned long>(g_unit_checksum)
       << " over " << static_cast<unsigned long>(g_encode.n) << " background units\n";
  line.flush();
  line << "timing cycle (simulated robot and person included): worst "
       << static_cast<unsigned long>(g_cycle_worst * kInstructionsPerCount) << " instructions at tick "
       << static_cast<unsigned long>(g_cycle_worst_tick) << " of a " << static_cast<unsigned long>(period * kInstructionsPerCount)
       << "-instruction period, overruns " << static_cast<unsigned long>(g_overruns) << '\n';
  line.flush();
  ok = ok && g_overruns == 0;

  const std::size_t used = coop_platform_stack_used();
  const bool guard_ok = !coop_platform_stack_guard_touched();
  line << "memory stack peak " << static_cast<unsigned long>(used) << " of "
       << static_cast<unsigned long>(coop_platform_stack_size()) << " bytes, guard band "
       << (guard_ok ? "intact" : "WRITTEN") << '\n';
  line.flush();
  ok = ok && guard_ok;
  line << "coop-board: " << (ok ? "PASS" : "FAIL") << '\n';
  line.flush();
  return ok ? 0 : 1;
}
