// coop-selftest: the core's math checked on the board (mps2-an500 under QEMU, or hardware), with
// the tiny harness of check.hpp. Prints one line per group and a summary; exits 0 only if every
// check passed (and the stack stayed clear of its guard band), else 1. A fault exits with 128 + n.
#include "check.hpp"
#include "coop/config.hpp"
#include "coop/platform/console.h"
#include "coop/platform/text.hpp"

namespace {

volatile int g_initialised_data = 42;  // .data: copied from flash by the reset handler
volatile int g_zeroed_bss;             // .bss: zeroed by the reset handler

// A dynamic initialiser (it reads a volatile), run through the init array by the reset handler
// after .data was copied: value is 43 only if both happened in that order.
struct ConstructorProbe {
  ConstructorProbe() noexcept : value(g_initialised_data + 1) {}
  int value;
};
ConstructorProbe g_constructor_probe;

}  // namespace

int main() {
  using coop::platform::Text;
  using coop::selftest::Group;

  Text<256> line;
  line << "coop-selftest: core math on the target (Scalar = double, " << sizeof(void*) * 8 << "-bit, "
       << coop::config::kJoints << " joints, control period ";
  line.fixed(coop::config::kControlPeriod_s * 1e3, 1) << " ms)\n";
  line.flush();

  {
    Group g("start-up: constructors ran, .data copied, .bss zeroed, FPU on");
    g.check(g_constructor_probe.value == 43, "static constructor ran after .data was copied");
    g.check(g_initialised_data == 42, ".data initialised");
    g.check(g_zeroed_bss == 0, ".bss zeroed");
    volatile double x = 2.0;
    g.check(x * x == 4.0, "double arithmetic");
  }
  coop::selftest::check_quaternions();
  coop::selftest::check_spd_sqrt();
  coop::selftest::check_path_frame();
  coop::selftest::check_rbf();

  const std::size_t used = coop_platform_stack_used();
  const std::size_t size = coop_platform_stack_size();
  const bool guard_ok = !coop_platform_stack_guard_touched();
  line << "  " << (guard_ok ? "PASS" : "FAIL") << "  stack: " << static_cast<unsigned long>(used) << " of "
       << static_cast<unsigned long>(size) << " bytes used (high-water mark), guard band "
       << (guard_ok ? "intact" : "WRITTEN") << "\n";
  line.flush();

  const int checks = Group::total_checks();
  const int failures = Group::total_failures();
  const bool ok = failures == 0 && guard_ok;
  line << "coop-selftest: " << (ok ? "PASS" : "FAIL") << ": " << checks - failures << " passed, " << failures
       << " failed\n";
  line.flush();
  return ok ? 0 : 1;
}
