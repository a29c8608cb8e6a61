// CppUTest runner shared by every host suite.
#include <CppUTest/CommandLineTestRunner.h>
#include <CppUTest/TestRegistry.h>

int main(int argc, char** argv) {
  // Eigen and the libraries we compare against (KDL, MuJoCo) allocate in static initialisers and
  // caches; CppUTest's new/delete leak overloads would misreport those. The core's own no-heap rule
  // is checked by the symbol audit and by EIGEN_NO_MALLOC, not here.
  MemoryLeakWarningPlugin::turnOffNewDeleteOverloads();
  return CommandLineTestRunner::RunAllTests(argc, argv);
}
