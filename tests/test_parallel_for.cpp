// parallel_for: every index once, on the worker its chunk names, whatever the team OpenMP
// gives (nested calls, several calling threads, more workers than cores); a chunk's exception
// reaches the caller after every chunk ran.
#include "amflat/parallel/parallel_for.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <stdexcept>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace amflat {
namespace {

// Each index's visits, and the worker and chunk that made them.
struct Visits {
  explicit Visits(std::size_t count) : times(count), worker(count, -1) {}
  std::vector<std::atomic<int>> times;
  std::vector<int> worker;
};

void expect_chunks(std::size_t count, int workers, const Visits& v) {
  const std::size_t chunk = (count + static_cast<std::size_t>(workers) - 1) / static_cast<std::size_t>(workers);
  for (std::size_t i = 0; i < count; ++i) {
    EXPECT_EQ(v.times[i].load(), 1) << "index " << i << " of " << count << " on " << workers << " workers";
    EXPECT_EQ(v.worker[i], workers <= 1 ? 0 : static_cast<int>(i / chunk)) << "index " << i;
  }
}

void visit(std::size_t count, int workers, Visits& v) {
  parallel_for(count, workers, [&](std::size_t begin, std::size_t end, int w) {
    for (std::size_t i = begin; i < end; ++i) {
      v.times[i].fetch_add(1);
      v.worker[i] = w;
    }
  });
}

TEST(ParallelFor, EveryIndexOnceInItsWorkersContiguousChunk) {
  for (std::size_t count : {0, 1, 2, 3, 7, 64, 1000})
    for (int workers : {1, 2, 3, 5, 16}) {  // 16: more than this machine's cores
      Visits v(count);
      visit(count, workers, v);
      expect_chunks(count, workers, v);
    }
}

TEST(ParallelFor, InterleavedPutsItemIOnWorkerIModuloWorkers) {
  for (std::size_t count : {0, 1, 5, 97})
    for (int workers : {1, 2, 3, 7}) {
      Visits v(count);
      parallel_for_interleaved(count, workers, [&](std::size_t i, int w) {
        v.times[i].fetch_add(1);
        v.worker[i] = w;
      });
      for (std::size_t i = 0; i < count; ++i) {
        EXPECT_EQ(v.times[i].load(), 1) << "item " << i << " of " << count;
        EXPECT_EQ(v.worker[i], static_cast<int>(i % static_cast<std::size_t>(workers))) << "item " << i;
      }
    }
}

TEST(ParallelFor, WorkerZeroIsTheCallingThread) {
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<std::thread::id> ids(4);
  parallel_for(4, 4, [&](std::size_t begin, std::size_t, int w) { ids[begin] = std::this_thread::get_id(), (void)w; });
  EXPECT_EQ(ids[0], caller);
}

TEST(ParallelFor, NestedCallsCoverEveryIndex) {
  constexpr std::size_t outer = 6, inner = 50;
  Visits v(outer * inner);
  parallel_for(outer, 3, [&](std::size_t begin, std::size_t end, int) {
    for (std::size_t o = begin; o < end; ++o)
      parallel_for(inner, 4, [&](std::size_t b, std::size_t e, int w) {
        for (std::size_t i = b; i < e; ++i) {
          v.times[o * inner + i].fetch_add(1);
          v.worker[o * inner + i] = w;
        }
      });
  });
  for (std::size_t o = 0; o < outer; ++o)
    for (std::size_t i = 0; i < inner; ++i) {
      EXPECT_EQ(v.times[o * inner + i].load(), 1);
      EXPECT_EQ(v.worker[o * inner + i], static_cast<int>(i / 13)) << "inner chunks of 13 (50 over 4)";
    }
}

TEST(ParallelFor, SeveralCallingThreadsAtOnce) {
  constexpr std::size_t count = 5000;
  std::vector<Visits> visits;
  visits.reserve(4);
  for (int t = 0; t < 4; ++t) visits.emplace_back(count);
  std::vector<std::thread> callers;
  for (int t = 0; t < 4; ++t)
    callers.emplace_back([&, t] {
      for (int repeat = 0; repeat < 20; ++repeat) {
        Visits v(count);
        visit(count, 2 + t % 2, v);
        if (repeat == 19) visit(count, 2 + t % 2, visits[static_cast<std::size_t>(t)]);
        for (std::size_t i = 0; i < count; ++i) ASSERT_EQ(v.times[i].load(), 1);
      }
    });
  for (std::thread& c : callers) c.join();
  for (int t = 0; t < 4; ++t) expect_chunks(count, 2 + t % 2, visits[static_cast<std::size_t>(t)]);
}

TEST(ParallelFor, AChunksExceptionReachesTheCallerAfterEveryChunkRan) {
  std::vector<std::atomic<int>> ran(4);
  try {
    parallel_for(4, 4, [&](std::size_t begin, std::size_t, int w) {
      ran[begin].fetch_add(1);
      if (w == 2) throw std::runtime_error("chunk 2");
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "chunk 2");
  }
  for (const auto& r : ran) EXPECT_EQ(r.load(), 1);
}

TEST(ParallelFor, WorksInAChildForkedAfterTheTeamRan) {
  // As a Python multiprocessing pool forked after a plan: libgomp's team is the parent's.
  Visits parent(1000);
  visit(1000, 2, parent);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    Visits v(1000);
    visit(1000, 2, v);
    bool once = true;
    for (std::size_t i = 0; i < 1000; ++i) once = once && v.times[i].load() == 1;
    ::_exit(once ? 0 : 1);
  }
  for (int waited = 0; waited < 1000; ++waited) {  // 10 s
    int status = 0;
    if (::waitpid(child, &status, WNOHANG) == child) {
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the child's indices were not each visited once";
      return;
    }
    ::usleep(10000);
  }
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  FAIL() << "the forked child hung in parallel_for";
}

#if defined(_OPENMP)
TEST(ParallelFor, RunsOnOpenMPsTeam) {
  // The team outlives a call (starting threads costs about 0.1 ms a call, at dozens a plan):
  // the chunks run inside OpenMP's parallel region, not on threads of their own.
  std::vector<int> inside(2, 0);
  parallel_for(2, 2, [&](std::size_t begin, std::size_t, int) { inside[begin] = omp_in_parallel() ? 1 : 0; });
  if (omp_get_thread_limit() >= 2) {  // num_threads(2) asks for two whatever OMP_NUM_THREADS says
    EXPECT_EQ(inside[0], 1);
    EXPECT_EQ(inside[1], 1);
  }
}
#endif

}  // namespace
}  // namespace amflat
