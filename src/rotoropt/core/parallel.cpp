#include "rotoropt/core/parallel.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

namespace rotoropt {

int thread_count(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void for_each_task(std::size_t n, int threads, const std::function<void(std::size_t)>& task) {
  std::vector<std::exception_ptr> errors(n);
  auto run = [&](std::size_t i) {
    try {
      task(i);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  };
  const int t = std::min<int>(thread_count(threads), static_cast<int>(n));
  if (t <= 1) {
    for (std::size_t i = 0; i < n; ++i) run(i);
  } else {
    tbb::task_arena arena(t);
    arena.execute([&] { tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { run(i); }); });
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace rotoropt
