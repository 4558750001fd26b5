// The step's thread pool (core/util/ThreadPool.hpp): every task runs exactly once per call, on
// a valid thread, whatever the block sizes; the caller sees every task's writes; the lowest
// failing task's exception is the one rethrown (the serial error); workers that went to sleep
// (past the spin) still take part in the next call; wake() is only a hint. The determinism of
// the threaded step itself is pinned by test_golden.cpp (2-4 threads).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/util/ThreadPool.hpp"

namespace riser {
namespace {

TEST(ThreadPool, EveryTaskOnceForAnyTaskCount) {
  for (int threads : {1, 2, 3, 4}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    for (int tasks : {1, 2, 3, 5, 16, 17, 100}) {
      std::vector<int> runs(tasks, 0);  // each task writes only its own element
      std::vector<int> on(tasks, -1);
      pool.run(tasks, [&](int t, int thread) {
        ++runs[t];
        on[t] = thread;
      });
      for (int t = 0; t < tasks; ++t) {
        EXPECT_EQ(runs[t], 1) << threads << " threads, " << tasks << " tasks, task " << t;
        EXPECT_GE(on[t], 0);
        EXPECT_LT(on[t], threads);
      }
    }
  }
}

TEST(ThreadPool, ManyCallsInARowKeepEveryWrite) {
  // Back-to-back calls, as the phases of a step: a late worker must never run a task of the
  // previous call, nor miss one of this one.
  ThreadPool pool(3);
  std::vector<long long> sum(8, 0);
  for (int call = 0; call < 2000; ++call)
    pool.run(8, [&](int t, int) { sum[t] += call; });
  const long long expected = 1999LL * 2000 / 2;
  for (long long s : sum) EXPECT_EQ(s, expected);
}

TEST(ThreadPool, LowestFailingTaskIsRethrownAfterAllFinished) {
  ThreadPool pool(2);
  std::atomic<int> finished{0};
  try {
    pool.run(16, [&](int t, int) {
      if (t == 11 || t == 5 || t == 13) throw std::runtime_error("task " + std::to_string(t));
      ++finished;
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "task 5");
  }
  EXPECT_EQ(finished.load(), 13);
  // The pool is usable after an error.
  std::atomic<int> again{0};
  pool.run(4, [&](int, int) { ++again; });
  EXPECT_EQ(again.load(), 4);
}

TEST(ThreadPool, SleepingWorkersTakePartAgain) {
  // Past the spin the workers sleep on the condition variable; a call (with or without a
  // wake() first) must still reach them, and both threads must work on a call whose tasks wait
  // for each other.
  ThreadPool pool(2);
  for (int round = 0; round < 3; ++round) {
    std::this_thread::sleep_for(std::chrono::duration<double>(20 * ThreadPool::kSpinSeconds));
    if (round == 1) pool.wake();
    std::atomic<int> arrived{0};
    std::vector<int> on(2, -1);
    pool.run(2, [&](int t, int thread) {
      on[t] = thread;
      ++arrived;
      // Each task waits (bounded) for the other to start: only two threads can pass together.
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (arrived.load() < 2 && std::chrono::steady_clock::now() < until) std::this_thread::yield();
    });
    EXPECT_EQ(arrived.load(), 2);
    EXPECT_NE(on[0], on[1]) << "round " << round << ": one thread ran both tasks";
  }
}

}  // namespace
}  // namespace riser
