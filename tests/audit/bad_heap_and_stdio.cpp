// DELIBERATELY BAD: breaks the core rules with heap allocation (new[], delete[], malloc, free, and an
// allocating std::vector) and printing (printf). It is compiled with exactly the core's compile rules
// (tools/cmake/CoopCoreRules.cmake: -fno-exceptions -fno-rtti, warnings as errors) into its own static
// library, coop_audit_bad, which nothing links. The test coop_audit_catches_violation runs the audit
// on that library and passes only if the audit FAILS and names these symbols: proof that the audit
// catches a violation. Never copy anything from here into core/.
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace coop::audit_bad {

int* volatile g_escape = nullptr;  // keeps the allocations observable, so they are not optimised out

int allocate_and_print(int n) {
  int* values = new int[static_cast<std::size_t>(n)];
  g_escape = values;
  for (int i = 0; i < n; ++i) values[i] = i;
  std::printf("coop audit bad TU: %d values at %p\n", n, static_cast<void*>(g_escape));
  const int first = g_escape[0];
  delete[] g_escape;

  void* raw = std::malloc(static_cast<std::size_t>(n) * sizeof(double));
  std::printf("malloc gave %p\n", raw);
  std::free(raw);

  std::vector<int> grows;
  for (int i = 0; i < n; ++i) grows.push_back(i);
  return first + static_cast<int>(grows.size());
}

}  // namespace coop::audit_bad
