/* Console and exit over Arm semihosting (platform/include/coop/platform/console.h). No newlib stdio,
 * no rdimon: librdimon's syscalls define _sbrk (a heap) and its stdio buffers allocate, and the board
 * images must link without any heap. QEMU prints SYS_WRITE0 text on its console and ends with the
 * code given to SYS_EXIT_EXTENDED. */
#include "coop/platform/console.h"
#include "semihosting.h"

void coop_platform_write(const char* text) {
  if (text && *text) (void)coop_semihost(COOP_SYS_WRITE0, text);
}

void coop_platform_exit(int code) {
  const uint32_t block[2] = {COOP_ADP_STOPPED_APPLICATION_EXIT, (uint32_t)code};
  (void)coop_semihost(COOP_SYS_EXIT_EXTENDED, block);
  /* A host without SYS_EXIT_EXTENDED: the plain call (success or failure only), then stop. */
  (void)coop_semihost(COOP_SYS_EXIT, (const void*)(uintptr_t)(code == 0 ? COOP_ADP_STOPPED_APPLICATION_EXIT : 0x20023u));
  for (;;) __asm__ volatile("wfi");
}
