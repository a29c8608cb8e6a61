/* The cycle timer of the board (coop/platform/board.h): SysTick on the processor clock, one interrupt per
 * control period. The interrupt counts periods and runs the period handler when one is set (a firmware
 * whose control runs in the interrupt); without one, the control loop runs in thread mode after
 * coop_board_wait_next_period() returns.
 * ARMv7-M ARM B3.3: SYST_CSR 0xE000E010 (ENABLE bit 0, TICKINT bit 1, CLKSOURCE bit 2 = processor clock),
 * SYST_RVR 0xE000E014 (24-bit reload), SYST_CVR 0xE000E018 (current, counts down); ICSR 0xE000ED04
 * (PENDSTSET bit 26). */
#include <stdint.h>

#include "coop/platform/board.h"

#define SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t*)0xE000E018u)
#define SCB_ICSR (*(volatile uint32_t*)0xE000ED04u)
#define SCB_SHPR3 (*(volatile uint32_t*)0xE000ED20u)

static volatile uint32_t g_periods COOP_DTCM_BSS(coop_timer_periods);
static uint32_t g_reload COOP_DTCM_BSS(coop_timer_reload);
static uint32_t g_last_period COOP_DTCM_BSS(coop_timer_last);
static uint64_t g_last_now COOP_DTCM_BSS(coop_timer_last_now);

static void (*volatile g_handler)(void) COOP_DTCM_BSS(coop_timer_handler);

COOP_ITCM_CODE void SysTick_Handler(void) {
  g_periods = g_periods + 1u;
  void (*const handler)(void) = g_handler;
  if (handler != 0) handler();
}

void coop_board_set_period_handler(void (*handler)(void)) { g_handler = handler; }

void coop_board_idle(void) { __asm volatile("wfi" ::: "memory"); }

int coop_board_timer_start(uint32_t rate_hz) {
  if (rate_hz == 0) return -1;
  const uint32_t counts = COOP_BOARD_CORE_CLOCK_HZ / rate_hz;
  if (counts < 2 || counts - 1u > 0x00FFFFFFu) return -1;
  SYST_CSR = 0;
  g_reload = counts - 1u;
  g_periods = 0;
  g_last_period = 0;
  g_last_now = 0;
  SYST_RVR = g_reload;
  SYST_CVR = 0;  /* any write clears the counter; it reloads on the next clock */
  SCB_SHPR3 = (SCB_SHPR3 & 0x00FFFFFFu) | (0x80u << 24);  /* SysTick priority: middle */
  SYST_CSR = (1u << 2) | (1u << 1) | (1u << 0);
  return 0;
}

void coop_board_timer_stop(void) { SYST_CSR = 0; }

uint32_t coop_board_timer_periods(void) { return g_periods; }

uint32_t coop_board_timer_counts_per_period(void) { return g_reload + 1u; }

uint32_t coop_board_wait_next_period(void) {
  while (g_periods == g_last_period) __asm volatile("wfi" ::: "memory");
  const uint32_t now = g_periods;
  const uint32_t began = now - g_last_period;
  g_last_period = now;
  return began;
}

COOP_ITCM_CODE uint64_t coop_board_timer_now(void) {
  uint32_t p1, p2, value, pending;
  do {
    p1 = g_periods;
    value = SYST_CVR;
    pending = SCB_ICSR & (1u << 26);
    p2 = g_periods;
  } while (p1 != p2);
  uint64_t periods = p1;
  /* Wrapped and its interrupt pending but not yet taken: the counter is already back near the reload. */
  if (pending && value > g_reload / 2u) ++periods;
  uint64_t now = periods * (uint64_t)(g_reload + 1u) + (uint64_t)(g_reload - value);
  /* Wrapped before the wrap was even pended (QEMU raises the interrupt when it next services its timers,
   * a few instructions after the counter reloaded): the count looks one period early. The clock never
   * runs backwards and is read at least once per period, so one period is what is missing. */
  if (now < g_last_now) now += (uint64_t)(g_reload + 1u);
  g_last_now = now;
  return now;
}
