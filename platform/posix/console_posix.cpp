// POSIX implementation of platform/include/coop/platform/console.h.
#include <cstdio>
#include <cstdlib>

#include "coop/platform/console.h"

extern "C" {

void coop_platform_write(const char* text) {
  if (text) std::fputs(text, stdout);
}

void coop_platform_exit(int code) {
  std::fflush(stdout);
  std::exit(code);
}

size_t coop_platform_stack_used(void) { return 0; }
size_t coop_platform_stack_size(void) { return 0; }
int coop_platform_stack_guard_touched(void) { return 0; }
void coop_platform_stack_repaint(void) {}

}  // extern "C"
