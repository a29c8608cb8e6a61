// Board probe: recurses until the main stack overflows. The MPU's no-access region over the stack's
// guard band (platform/mps2_an500/startup.c) must turn the first push into it into a reported fault
// ("stack overflow") and end QEMU with 128 + 4 (MemManage) before anything below the stack is touched
// (test coop_board_stack_overflow_is_a_fault).
#include <cstddef>
#include <cstdint>

#include "coop/platform/console.h"

namespace {

volatile std::uint32_t sink = 0;

// Each level keeps 256 bytes live on the stack; the compiler cannot turn it into a loop.
__attribute__((noinline)) std::uint32_t deeper(std::uint32_t n) {
  volatile std::uint32_t frame[64];
  for (std::size_t i = 0; i < 64; ++i) frame[i] = n + std::uint32_t(i);
  const std::uint32_t below = deeper(n + 1);
  return frame[n % 64] + below;
}

}  // namespace

int main() {
  coop_platform_write("stack probe: recursing until the stack overflows\n");
  sink = deeper(0);
  coop_platform_write("stack probe: returned, no fault\n");
  return 0;
}
