#include "planners/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace mrsim::planners {

void ParallelFor(long n, int jobs, const std::function<void(long, int)>& f) {
  std::vector<std::exception_ptr> errors(static_cast<size_t>(std::max<long>(n, 0)));
  std::atomic<long> next{0};
  auto work = [&](int worker) {
    for (long t; (t = next.fetch_add(1)) < n;) {
      try {
        f(t, worker);
      } catch (...) {
        errors[static_cast<size_t>(t)] = std::current_exception();
      }
    }
  };
  const int threads = static_cast<int>(std::max<long>(1, std::min<long>(jobs, n)));
  std::vector<std::thread> pool;
  for (int w = 1; w < threads; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace mrsim::planners
