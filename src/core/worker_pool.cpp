#include "polygmap/core/worker_pool.hpp"

#include <algorithm>
#if defined(__linux__)
#include <sched.h>
#endif
#include <chrono>
#include <stdexcept>
#include <string>

namespace polygmap {

namespace {
// How long an idle worker keeps spinning for the next loop before it sleeps: a frame's loops
// follow each other within microseconds to a few hundred (the sequential parts between them), a
// sleeping worker takes tens of microseconds to wake.
constexpr auto kSpin = std::chrono::microseconds(300);
// How long the caller spins for the last tasks of a loop before it sleeps on them.
constexpr auto kCallerSpin = std::chrono::microseconds(200);

inline void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}
}  // namespace

WorkerPool::WorkerPool(int threads) {
  if (threads < 1 || threads > kMaxThreads) {
    throw std::invalid_argument("WorkerPool: threads must be in [1, " + std::to_string(kMaxThreads) + "], got " +
                                std::to_string(threads));
  }
  threads_ = threads;
  workers_.reserve(static_cast<size_t>(threads - 1));
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { workerLoop(i); });
}

WorkerPool::~WorkerPool() {
  stop_.store(true, std::memory_order_release);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

int WorkerPool::hardwareThreads() {
#if defined(__linux__)
  // The cores this process may run on (taskset, cgroups' cpusets), not all the machine has:
  // workers beyond them would only take turns with the caller.
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return std::min(n, kMaxThreads);
  }
#endif
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(std::min<unsigned>(n, kMaxThreads));
}

void WorkerPool::wake() {
  if (workers_.empty()) return;
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_all();
}

bool WorkerPool::claim(uint32_t gen, int& task) {
  uint64_t s = state_.load(std::memory_order_acquire);
  for (;;) {
    if (static_cast<uint32_t>(s >> 32) != gen) return false;
    const int n = static_cast<int>((s >> 16) & 0xffffu), next = static_cast<int>(s & 0xffffu);
    if (next >= n) return false;
    if (state_.compare_exchange_weak(s, s + 1, std::memory_order_acq_rel, std::memory_order_acquire)) {
      task = next;
      return true;
    }
  }
}

void WorkerPool::runTasks(uint32_t gen, int thread) {
  int task = 0;
  while (claim(gen, task)) {
    // The loop's function and context were published before its generation (release/acquire
    // on state_), and stay until its last task is done.
    call_.load(std::memory_order_relaxed)(ctx_.load(std::memory_order_relaxed), task, thread);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
  }
}

void WorkerPool::dispatch(int n, Call call, void* ctx) {
  if (n > 0xffff) throw std::invalid_argument("WorkerPool::run: at most 65535 tasks per loop");
  call_.store(call, std::memory_order_relaxed);
  ctx_.store(ctx, std::memory_order_relaxed);
  pending_.store(n, std::memory_order_relaxed);
  const uint32_t gen = static_cast<uint32_t>(state_.load(std::memory_order_relaxed) >> 32) + 1;
  state_.store((static_cast<uint64_t>(gen) << 32) | (static_cast<uint64_t>(n) << 16), std::memory_order_release);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_all();  // a futex call only when a worker sleeps
  runTasks(gen, 0);
  // The tasks the workers claimed: spin briefly, then sleep on the count.
  const auto t0 = std::chrono::steady_clock::now();
  for (int spins = 0;; ++spins) {
    const int p = pending_.load(std::memory_order_acquire);
    if (p == 0) return;
    if ((spins & 63) == 63 && std::chrono::steady_clock::now() - t0 > kCallerSpin) {
      pending_.wait(p, std::memory_order_acquire);
      continue;
    }
    cpuRelax();
  }
}

void WorkerPool::workerLoop(int index) {
  uint32_t last_gen = 0;
  auto spin_start = std::chrono::steady_clock::now();
  for (int spins = 0;; ++spins) {
    if (stop_.load(std::memory_order_acquire)) return;
    const uint32_t gen = static_cast<uint32_t>(state_.load(std::memory_order_acquire) >> 32);
    if (gen != last_gen) {
      last_gen = gen;
      runTasks(gen, index);
      spin_start = std::chrono::steady_clock::now();
      continue;
    }
    if ((spins & 63) != 63 || std::chrono::steady_clock::now() - spin_start < kSpin) {
      cpuRelax();
      continue;
    }
    // Sleep until the next dispatch() or wake(). A loop published after the check below bumps
    // wake_ after it, so wait() returns at once.
    const uint32_t w = wake_.load(std::memory_order_acquire);
    if (static_cast<uint32_t>(state_.load(std::memory_order_acquire) >> 32) != last_gen ||
        stop_.load(std::memory_order_acquire)) {
      continue;
    }
    wake_.wait(w, std::memory_order_acquire);
    spin_start = std::chrono::steady_clock::now();
  }
}

}  // namespace polygmap
