// Board probe: reads unmapped memory. The BusFault handler must report it over semihosting and end
// QEMU with 128 + 5 (test coop_board_fault_is_reported).
#include <cstdint>

#include "coop/platform/console.h"

int main() {
  coop_platform_write("fault probe: reading 0x30000000 (nothing is mapped there on the mps2-an500)\n");
  const volatile std::uint32_t* unmapped = reinterpret_cast<const volatile std::uint32_t*>(0x30000000u);
  const std::uint32_t value = *unmapped;
  coop_platform_write(value == 0 ? "fault probe: read returned 0, no fault\n" : "fault probe: no fault\n");
  return 0;
}
