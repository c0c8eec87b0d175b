#pragma once
/// @file A small fixed pool of worker threads for the loops of one frame (perception's image bands
/// and regions): the calling thread and the workers claim the loop's tasks in order, and run()
/// returns when all are done. Nothing is allocated per loop, so a warm frame stays allocation
/// free; with one thread there are no workers and run() is a plain loop.
///
/// Between loops of a frame the workers spin for a short while (the next loop usually follows
/// within microseconds), then sleep on a futex until the next loop (between frames).

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace polygmap {

class WorkerPool {
 public:
  /// `threads` >= 1: the calling thread plus threads - 1 workers (started here, stopped by the
  /// destructor). Throws std::invalid_argument for threads < 1 or > kMaxThreads.
  explicit WorkerPool(int threads = 1);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  static constexpr int kMaxThreads = 64;
  /// The cores this process may run on (its CPU affinity: `taskset -c 1` gives 1), at least 1.
  static int hardwareThreads();

  /// Threads that run the tasks: the caller and the workers.
  int threads() const { return threads_; }

  /// Runs f(task, thread) for every task in [0, n) (n < 65536) and returns when all have run.
  /// Tasks are claimed in increasing order by whichever thread is free, so which thread runs a
  /// task varies; `thread` (in [0, threads())) identifies the running thread's own scratch. f must
  /// not throw, and must not call run() itself. Not to be called by two threads at once.
  template <class F>
  void run(int n, F&& f) {
    if (n <= 0) return;
    if (threads_ == 1 || n == 1) {
      for (int i = 0; i < n; ++i) f(i, 0);
      return;
    }
    using Fn = std::remove_reference_t<F>;
    dispatch(n, [](void* ctx, int task, int thread) { (*static_cast<Fn*>(ctx))(task, thread); },
             const_cast<void*>(static_cast<const void*>(&f)));
  }

  /// Tells the workers a loop is coming soon, so that they are awake (spinning) when it does:
  /// a sleeping worker takes tens of microseconds to wake. Optional.
  void wake();

 private:
  using Call = void (*)(void*, int, int);
  void dispatch(int n, Call call, void* ctx);
  void workerLoop(int index);
  // Claims the next task of loop `gen`; false when that loop has none left (or is over).
  bool claim(uint32_t gen, int& task);
  void runTasks(uint32_t gen, int thread);

  int threads_ = 1;
  // The loop in progress: generation (bits 32-63), task count (16-31), next task (0-15).
  std::atomic<uint64_t> state_{0};
  std::atomic<Call> call_{nullptr};
  std::atomic<void*> ctx_{nullptr};
  std::atomic<int> pending_{0};     // tasks of the current loop not finished
  std::atomic<uint32_t> wake_{0};   // bumped by dispatch() and wake(): what sleeping workers wait on
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;
};

}  // namespace polygmap
