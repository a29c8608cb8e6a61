// Board probe that must NOT link: the board has no heap (no _sbrk; linker/mps2_an500.ld). Built only
// by the test coop_board_heap_is_link_error, which passes when the link fails on _sbrk.
#include <cstdlib>

#include "coop/platform/console.h"

int main() {
  void* volatile p = std::malloc(64);
  coop_platform_write(p ? "heap probe: malloc worked\n" : "heap probe: malloc returned null\n");
  std::free(p);
  int* volatile q = new int[8];
  delete[] q;
  return 0;
}
