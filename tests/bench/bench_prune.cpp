// Placeholder: the benchmark lands with its issue.
#include <benchmark/benchmark.h>
BENCHMARK_MAIN();
