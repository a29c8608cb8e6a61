/* Arm semihosting (Semihosting for AArch32 and AArch64, v2.0): the host debugger or QEMU
 * (-semihosting) serves these calls. Only what the board images need. */
#ifndef COOP_MPS2_SEMIHOSTING_H
#define COOP_MPS2_SEMIHOSTING_H

#include <stdint.h>

#define COOP_SYS_WRITE0 0x04u        /* write a NUL-terminated string to the console */
#define COOP_SYS_EXIT 0x18u          /* report an exception to the host (no exit code on AArch32) */
#define COOP_SYS_EXIT_EXTENDED 0x20u /* the same, with a parameter block carrying the exit code */
#define COOP_ADP_STOPPED_APPLICATION_EXIT 0x20026u

/* Thumb: bkpt 0xAB with the operation in r0 and its argument in r1; the result comes back in r0. */
static inline uint32_t coop_semihost(uint32_t operation, const void* argument) {
  register uint32_t r0 __asm__("r0") = operation;
  register const void* r1 __asm__("r1") = argument;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

#endif
