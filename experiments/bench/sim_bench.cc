// Simulation benchmarks (issue 3).
#include <benchmark/benchmark.h>
