// A thread count the caller chooses, not TBB's default of every core: the
// portal runs several jobs at once and benchmarks compare 1 and 2 threads.
#pragma once

#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

namespace gtbench::registration {

// Runs f() where at most `threads` threads take its tasks: the current
// arena when it has exactly that many slots (TBB's default one on a
// machine with that many cores), else a new arena. Creating one costs a
// worker wake-up per call, which on this VM ate the second thread's gain
// in the registration loop's per-iteration sums.
template <typename F>
void InArena(int threads, const F& f) {
  if (tbb::this_task_arena::max_concurrency() == threads) {
    f();
    return;
  }
  tbb::task_arena arena(threads);
  arena.execute(f);
}

// Below this many items a second thread costs more (arena start-up, the
// wake-up of a worker on a loaded machine) than it saves: the 397-point
// bunny ran 1.3 ms on one thread and 4.7 ms CPU on two.
inline constexpr size_t kMinParallelItems = 1024;

// Calls body(begin, end) over [0, n) split into ranges, on `threads` threads
// (1: inline on the calling thread, no TBB at all).
template <typename Body>
void ParallelForRanges(int threads, size_t n, const Body& body) {
  if (threads <= 1 || n < kMinParallelItems) {
    body(size_t{0}, n);
    return;
  }
  InArena(threads, [&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64),
                      [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
  });
}

// Runs a() and b(), side by side when threads >= 2 (each should then use
// half the threads), one after the other on the calling thread otherwise.
template <typename A, typename B>
void ParallelInvoke(int threads, const A& a, const B& b) {
  if (threads <= 1) {
    a();
    b();
    return;
  }
  InArena(threads, [&] { tbb::parallel_invoke(a, b); });
}

// Reduces body(begin, end, &partial) partials with join(&into, from).
template <typename T, typename Body, typename Join>
T ParallelReduce(int threads, size_t n, const T& identity, const Body& body, const Join& join) {
  if (threads <= 1 || n < kMinParallelItems) {
    T result = identity;
    body(size_t{0}, n, &result);
    return result;
  }
  T result = identity;
  InArena(threads, [&] {
    result = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, n, 128), identity,
        [&](const tbb::blocked_range<size_t>& r, T partial) {
          body(r.begin(), r.end(), &partial);
          return partial;
        },
        [&](T a, const T& b) {
          join(&a, b);
          return a;
        });
  });
  return result;
}

}  // namespace gtbench::registration
