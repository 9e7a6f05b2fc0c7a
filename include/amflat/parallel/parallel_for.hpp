// Work over an index range on a few threads, in contiguous chunks, for the dense checks of a
// trajectory (thousands of independent flatness-map evaluations). Each index is written by
// one thread only and reductions stay with the caller, in index order, so results do not
// depend on the thread count. Compiled with OpenMP (the libraries are) the chunks run on
// OpenMP's team of threads, otherwise each on a thread of its own.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#include <pthread.h>

#include <atomic>
#endif

namespace amflat {

#if defined(_OPENMP)
namespace parallel_detail {

// GNU libgomp's team does not survive fork(): a child's first parallel region waits for
// threads that exist only in its parent (a Python multiprocessing pool forked after a plan
// hung). The handler, registered before the first region, sends a forked child to threads of
// its own.
inline std::atomic<bool>& in_forked_child() {
  static std::atomic<bool> forked{false};
  return forked;
}

inline bool team_usable() {
  static const bool registered = pthread_atfork(nullptr, nullptr, [] { in_forked_child() = true; }) == 0;
  return registered && !in_forked_child();
}

}  // namespace parallel_detail
#endif

// The threads to use for `count` items: `threads` (0: one per core), at most one per
// `grain` items, at least 1.
inline int thread_count(int threads, std::size_t count, std::size_t grain = 512) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int wanted = threads > 0 ? threads : cores;
  const std::size_t by_work = std::max<std::size_t>(1, count / std::max<std::size_t>(1, grain));
  return static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(wanted), by_work)));
}

// Calls body(begin, end, worker) for `workers` contiguous chunks of [0, count), worker 0 on
// the calling thread. The first exception a chunk throws is rethrown here after all joined.
template <class Body>
void parallel_for(std::size_t count, int workers, const Body& body) {
  if (workers <= 1 || count < 2) {
    body(std::size_t{0}, count, 0);
    return;
  }
  const std::size_t chunk = (count + static_cast<std::size_t>(workers) - 1) / static_cast<std::size_t>(workers);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(workers));
  auto run = [&](int w) {
    const std::size_t begin = std::min(count, chunk * static_cast<std::size_t>(w));
    const std::size_t end = std::min(count, begin + chunk);
    try {
      body(begin, end, w);
    } catch (...) {
      errors[static_cast<std::size_t>(w)] = std::current_exception();
    }
  };
#if defined(_OPENMP)
  // OpenMP's team persists between calls: a call costs microseconds where starting threads
  // cost about 0.1 ms, at dozens of calls per plan. A smaller team (a nested call) runs the
  // chunks in turn; each chunk keeps its worker index, so the results do not change.
  if (parallel_detail::team_usable()) {
#pragma omp parallel num_threads(workers)
    {
      const int team = omp_get_num_threads();
      for (int w = omp_get_thread_num(); w < workers; w += team) run(w);
    }
  } else
#endif
  {
    std::vector<std::thread> threads;
    threads.reserve(static_cast<std::size_t>(workers) - 1);
    for (int w = 1; w < workers; ++w) threads.emplace_back(run, w);
    run(0);
    for (std::thread& t : threads) t.join();
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

// Calls body(i, worker) for every i in [0, count), item i on worker i % workers (worker 0 on
// the calling thread): for items of uneven cost in runs (a plan's collocation points, whose
// map Jacobians cost a few clearance points'), where contiguous chunks leave a worker waiting.
template <class Body>
void parallel_for_interleaved(std::size_t count, int workers, const Body& body) {
  const std::size_t stride = static_cast<std::size_t>(std::max(1, workers));
  parallel_for(stride, workers, [&](std::size_t first, std::size_t, int w) {
    for (std::size_t i = first; i < count; i += stride) body(i, w);
  });
}

}  // namespace amflat
