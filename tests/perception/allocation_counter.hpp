#pragma once
// Heap allocations counted by interposing the C allocator in the test executable that includes
// this header (include it from one file of an executable only: it defines malloc and friends).
// Every C++ and OpenCV allocation reaches malloc, calloc, realloc, posix_memalign, aligned_alloc
// or memalign, so this sees operator new, cv::Mat buffers and OpenCV's scratch alike. With
// POLYGMAP_ALLOC_TRACE set, each counted allocation prints its size and a backtrace to stderr
// (resolve the addresses with addr2line -f -C -e <the test executable>).
#include <execinfo.h>
#include <malloc.h>  // glibc declares these noexcept (__THROW), as the definitions below are
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
}

namespace polygmap::testing::detail {
inline std::atomic<bool> counting{false};
inline std::atomic<long> allocations{0}, bytes{0};
inline const bool trace = std::getenv("POLYGMAP_ALLOC_TRACE") != nullptr;

inline void count(size_t n) {
  if (!counting.load(std::memory_order_relaxed)) return;
  allocations.fetch_add(1, std::memory_order_relaxed);
  bytes.fetch_add(static_cast<long>(n), std::memory_order_relaxed);
  static thread_local bool tracing = false;  // backtrace() may allocate itself
  if (trace && !tracing) {
    tracing = true;
    void* frames[16];
    const int k = backtrace(frames, 16);
    char line[64];
    const int len = std::snprintf(line, sizeof line, "allocation of %zu bytes\n", n);
    if (write(2, line, static_cast<size_t>(len)) < 0) {
    }
    backtrace_symbols_fd(frames + 2, k - 2, 2);
    tracing = false;
  }
}
}  // namespace polygmap::testing::detail

extern "C" {
void* malloc(size_t n) noexcept {
  polygmap::testing::detail::count(n);
  return __libc_malloc(n);
}
void* calloc(size_t m, size_t n) noexcept {
  polygmap::testing::detail::count(m * n);
  return __libc_calloc(m, n);
}
void* realloc(void* p, size_t n) noexcept {
  polygmap::testing::detail::count(n);
  return __libc_realloc(p, n);
}
int posix_memalign(void** p, size_t a, size_t n) noexcept {
  polygmap::testing::detail::count(n);
  *p = __libc_memalign(a, n);
  return *p ? 0 : 12;  // ENOMEM
}
void* aligned_alloc(size_t a, size_t n) noexcept {
  polygmap::testing::detail::count(n);
  return __libc_memalign(a, n);
}
void* memalign(size_t a, size_t n) noexcept {
  polygmap::testing::detail::count(n);
  return __libc_memalign(a, n);
}
}

namespace polygmap::testing {

/// Counts the heap allocations (of any thread) made while it is alive.
class AllocationCounter {
 public:
  AllocationCounter() {
    detail::allocations = 0;
    detail::bytes = 0;
    detail::counting = true;
  }
  ~AllocationCounter() { stop(); }
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  /// Stops counting (the destructor does too); count() and bytes() keep their values.
  void stop() { detail::counting = false; }
  long count() const { return detail::allocations.load(); }
  long bytes() const { return detail::bytes.load(); }
};

}  // namespace polygmap::testing
