// Independent tasks on threads (oneTBB): the flight conditions of one design, the points of a sweep.
// Each task writes only its own result, so that the results do not depend on the thread count.
#pragma once

#include <cstddef>
#include <functional>

namespace rotoropt {

// The thread count of `requested`: itself if positive, otherwise the machine's cores (at least 1).
int thread_count(int requested);

// task(i) for i = 0 … n − 1 on at most `threads` threads (1: in order on this thread, without TBB).
// Every task runs even if another fails; then the exception of the lowest failing i is rethrown, so
// that which error is reported does not depend on the thread count either.
void for_each_task(std::size_t n, int threads, const std::function<void(std::size_t)>& task);

}  // namespace rotoropt
