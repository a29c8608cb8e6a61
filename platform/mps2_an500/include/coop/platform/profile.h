/* The target profile of the Cortex-M7 board (ETL-style: one header per target with its figures; another
 * board brings its own platform/<board>/include/coop/platform/profile.h). Read by the board images, never
 * by the core. */
#ifndef COOP_PLATFORM_PROFILE_H
#define COOP_PLATFORM_PROFILE_H

/* Worst Controller::tick on this board, in every state, in executed instructions: a deterministic count
 * under QEMU -icount shift=0, not a time. 100k instructions is 21 % of a 1 ms period at 480 MHz if one
 * instruction took one cycle (docs/porting.md: the caveat). */
#define COOP_PROFILE_CONTROL_TICK_BUDGET_INSTRUCTIONS 100000u
/* The worst control tick at most this many percent of the median one: a loop provisioned for its worst
 * tick wastes little of the period. */
#define COOP_PROFILE_CONTROL_TICK_MAX_WORST_OVER_MEDIAN_PERCENT 130u
/* Worst background unit of the learning (at most config::kEncodeSamplesPerSlice samples); in the
 * scheduled image it shares the period with the tick. */
#define COOP_PROFILE_ENCODE_TICK_BUDGET_INSTRUCTIONS 250000u

#endif
