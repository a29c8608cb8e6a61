// Entry point of coop_bench: every tools/benchmarks/*.cpp registers its benchmarks with
// BENCHMARK(...); tools/bench runs them all and pairs compare/<name>/coop with compare/<name>/<peer>.
#include <benchmark/benchmark.h>

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
