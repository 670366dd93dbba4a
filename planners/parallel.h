#pragma once
/// @file
/// A minimal fork-join loop for independent planning work (EPO episodes,
/// Dec-VMCPSO planning orders). Results go into per-task slots, so the
/// order of execution, and with it the thread count, never changes them.

#include <functional>

namespace mrsim::planners {

/// Runs f(task, worker) for task = 0..n-1 on up to `jobs` threads (worker in
/// 0..jobs-1, for per-thread scratch); the calling thread is worker 0.
/// Rethrows the exception of the lowest failing task after all have run.
void ParallelFor(long n, int jobs, const std::function<void(long, int)>& f);

}  // namespace mrsim::planners
