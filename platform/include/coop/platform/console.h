/* The platform's console and process interface, the same on every target (C and C++):
 *  - POSIX host (platform/posix): stdout and exit().
 *  - mps2-an500 board (platform/mps2_an500): Arm semihosting (SYS_WRITE0, SYS_EXIT_EXTENDED), so
 *    QEMU's -semihosting prints the text and ends with the code. No stdio, no heap.
 * The core never calls this: only tools, tests and board images do. */
#ifndef COOP_PLATFORM_CONSOLE_H
#define COOP_PLATFORM_CONSOLE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Write a NUL-terminated string to the console, as is (no newline added). */
void coop_platform_write(const char* text);

/* End the program with exit code `code` (0 = success). On the board QEMU exits with that code. */
__attribute__((noreturn)) void coop_platform_exit(int code);

/* Bytes of the main stack ever used (high-water mark of the painted stack) and its size.
 * Host: 0 and 0 (not measured). */
size_t coop_platform_stack_used(void);
size_t coop_platform_stack_size(void);
/* Non-zero if the stack's guard band (its lowest bytes on the board) was ever written. On the board the
 * guard band is an MPU no-access region: a push into it is a fault ("stack overflow"), not a write. */
int coop_platform_stack_guard_touched(void);
/* Paint the unused stack below the caller's frame again, so that the next coop_platform_stack_used()
 * measures what runs from here on (start-up steps). Host: nothing. */
void coop_platform_stack_repaint(void);

#ifdef __cplusplus
}
#endif

/* Place a large static object in the board's explicit buffer region (.buffers in the linker script,
 * zeroed at reset) instead of the general .bss. On the host it is an ordinary static. */
#if defined(COOP_BOARD_MPS2_AN500)
#define COOP_STATIC_BUFFER(name) __attribute__((section(".bss.coop_buffers." #name), aligned(16)))
#else
#define COOP_STATIC_BUFFER(name)
#endif

#endif
