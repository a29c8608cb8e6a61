/* Board-only platform interface (images for a board, never the host): placement of hot code and data,
 * and the cycle timer that drives the 1 kHz control loop. Implemented in platform/mps2_an500 (timer.c);
 * placement in linker/coop_sections.ld. docs/porting.md tells what another board provides. */
#ifndef COOP_PLATFORM_BOARD_H
#define COOP_PLATFORM_BOARD_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Hot code into ITCM, hot data into DTCM (on boards without TCMs: the ordinary memories). */
#define COOP_ITCM_CODE __attribute__((section(".itcm_text"), noinline))
#define COOP_DTCM_BSS(name) __attribute__((section(".dtcm_bss." #name)))
#define COOP_DTCM_DATA(name) __attribute__((section(".dtcm_data." #name)))

/* Core clock of the board [Hz]; the cycle timer counts it. mps2-an500 (QEMU): 25 MHz. With QEMU's
 * -icount shift=0 one executed instruction is 1 ns of virtual time, so one count = 40 instructions. */
#ifndef COOP_BOARD_CORE_CLOCK_HZ
#define COOP_BOARD_CORE_CLOCK_HZ 25000000u
#endif

/* Start the cycle timer (SysTick on the core clock, interrupt every 1/rate_hz s). 0 on success, -1 when
 * the period does not fit SysTick's 24-bit reload. */
int coop_board_timer_start(uint32_t rate_hz);
/* Stop it (no more interrupts). */
void coop_board_timer_stop(void);
/* Periods elapsed since the start (incremented by the interrupt). */
uint32_t coop_board_timer_periods(void);
/* Sleep (wfi) until the next period begins; returns the number of periods that began since the previous
 * call (1 when on time, > 1 when the loop overran). */
uint32_t coop_board_wait_next_period(void);
/* A continuous count of core-clock ticks since the start (periods x reload + the current count),
 * consistent across a wrap. */
uint64_t coop_board_timer_now(void);
/* Counts per period. */
uint32_t coop_board_timer_counts_per_period(void);
/* Run `handler` in the cycle timer's interrupt, once per period, after the period is counted (NULL: none).
 * A firmware that runs its control in the interrupt and its other work in thread mode sets it before
 * coop_board_timer_start(). The handler runs at the timer's priority; a period that begins while it still
 * runs is handled right after it returns (it never nests). */
void coop_board_set_period_handler(void (*handler)(void));
/* Sleep until the next interrupt (wfi): the thread-mode loop's idle. */
void coop_board_idle(void);

#ifdef __cplusplus
}
#endif

#endif
