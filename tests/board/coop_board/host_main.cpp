// coop-board-host: the coop-board scenario (scenario.hpp) on the host, for the host-vs-board comparison
// (compare_host_board.sh). Same trace lines as the board image, no timing.
#include "coop/platform/console.h"
#include "scenario.hpp"

int main() {
  coop_platform_write("coop-board-host: Algorithm 1 on the model plant with the scripted co-worker (host)\n");
  coop::board::Scenario& sc = coop::board::scenario();
  if (!sc.init()) return 1;
  bool running = true;
  while (running) {
    sc.sense();
    (void)sc.background();
    sc.control();
    running = sc.actuate();
  }
  const bool ok = !sc.failed() && sc.finish();
  coop_platform_write(ok ? "coop-board-host: PASS\n" : "coop-board-host: FAIL\n");
  return ok ? 0 : 1;
}
