// The main of every benchmark executable: Google Benchmark's, with the heap allocator in the
// context header, since it changes planning times by a quarter (core/allocator.hpp).

#include "core/allocator.hpp"

#include <benchmark/benchmark.h>

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("heap", fras::allocator_name());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
