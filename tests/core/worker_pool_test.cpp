// WorkerPool: every task of a loop runs exactly once, on a thread index in range, before run()
// returns; loops follow each other without losing or repeating tasks (also after the workers
// went to sleep); bad thread counts are refused.
#include <atomic>
#include <chrono>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "polygmap/core/worker_pool.hpp"

namespace polygmap {
namespace {

TEST(WorkerPool, EveryTaskRunsOnceOnAThreadInRange) {
  for (const int threads : {1, 2, 3, 8}) {
    WorkerPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (const int n : {1, 2, 3, 7, 64, 1000}) {
      std::vector<std::atomic<int>> runs(static_cast<size_t>(n));
      std::vector<int> thread_of(static_cast<size_t>(n), -1);
      pool.run(n, [&](int task, int thread) {
        runs[static_cast<size_t>(task)].fetch_add(1);
        thread_of[static_cast<size_t>(task)] = thread;
      });
      for (int i = 0; i < n; ++i) {
        EXPECT_EQ(runs[static_cast<size_t>(i)].load(), 1) << threads << " threads, task " << i << " of " << n;
        EXPECT_GE(thread_of[static_cast<size_t>(i)], 0);
        EXPECT_LT(thread_of[static_cast<size_t>(i)], threads);
      }
    }
  }
}

TEST(WorkerPool, TheWorkersShareTheTasks) {
  // Tasks that take a while each: with 2 threads both take some (the caller alone would run
  // them in sequence; a worker claims the next free one).
  WorkerPool pool(2);
  std::atomic<int> by_worker{0};
  pool.run(16, [&](int, int thread) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (thread == 1) by_worker.fetch_add(1);
  });
  EXPECT_GT(by_worker.load(), 0);
  EXPECT_LT(by_worker.load(), 16);
}

TEST(WorkerPool, ManyLoopsInARowAndAfterTheWorkersSlept) {
  WorkerPool pool(3);
  long sum = 0;
  for (int loop = 0; loop < 2000; ++loop) {
    std::atomic<long> s{0};
    pool.run(5, [&](int task, int) { s.fetch_add(task + 1); });
    sum += s.load();
  }
  EXPECT_EQ(sum, 2000L * 15);
  // Idle for longer than the workers spin: they sleep, and the next loop wakes them.
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  pool.wake();
  std::atomic<int> count{0};
  pool.run(100, [&](int, int) { count.fetch_add(1); });
  EXPECT_EQ(count.load(), 100);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  count = 0;
  pool.run(100, [&](int, int) { count.fetch_add(1); });
  EXPECT_EQ(count.load(), 100);
}

TEST(WorkerPool, OneThreadRunsInOrderOnTheCaller) {
  WorkerPool pool(1);
  std::vector<int> order;
  const std::thread::id me = std::this_thread::get_id();
  bool on_caller = true;
  pool.run(5, [&](int task, int thread) {
    order.push_back(task);
    on_caller = on_caller && thread == 0 && std::this_thread::get_id() == me;
  });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(on_caller);
  pool.run(0, [&](int, int) { ADD_FAILURE() << "no task to run"; });
}

TEST(WorkerPool, BadThreadCountsAreRefused) {
  EXPECT_THROW(WorkerPool(0), std::invalid_argument);
  EXPECT_THROW(WorkerPool(-1), std::invalid_argument);
  EXPECT_THROW(WorkerPool(WorkerPool::kMaxThreads + 1), std::invalid_argument);
  EXPECT_GE(WorkerPool::hardwareThreads(), 1);
}

}  // namespace
}  // namespace polygmap
