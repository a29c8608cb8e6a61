// Board probe: main returns 3; QEMU must exit with 3 (test coop_board_exit_code).
#include "coop/platform/console.h"

int main() {
  coop_platform_write("exit code probe: returning 3\n");
  return 3;
}
