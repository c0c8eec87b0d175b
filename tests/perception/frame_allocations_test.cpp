// The "no heap allocation per frame once warm": heap allocations of PlaneExtractor::extract
// counted by interposing the C allocator in this executable (every C++ and OpenCV allocation
// reaches malloc, calloc, realloc, posix_memalign, aligned_alloc or memalign). With
// POLYGMAP_ALLOC_TRACE set, each counted allocation prints its size and a backtrace to stderr
// (resolve addresses with addr2line -f -C -e <this executable>).
#include <execinfo.h>
#include <malloc.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "polygmap/perception/plane_extractor.hpp"
#include "synthetic_stairs.hpp"

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
}

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0}, g_bytes{0};
const bool g_trace = std::getenv("POLYGMAP_ALLOC_TRACE") != nullptr;

void count(size_t n) {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  g_bytes.fetch_add(static_cast<long>(n), std::memory_order_relaxed);
  static thread_local bool tracing = false;  // backtrace() may allocate itself
  if (g_trace && !tracing) {
    tracing = true;
    void* frames[16];
    const int k = backtrace(frames, 16);
    char line[64];
    const int len = std::snprintf(line, sizeof line, "allocation of %zu bytes\n", n);
    if (write(2, line, static_cast<size_t>(len)) < 0) {}
    backtrace_symbols_fd(frames + 2, k - 2, 2);
    tracing = false;
  }
}
}  // namespace

extern "C" {
void* malloc(size_t n) {
  count(n);
  return __libc_malloc(n);
}
void* calloc(size_t m, size_t n) {
  count(m * n);
  return __libc_calloc(m, n);
}
void* realloc(void* p, size_t n) {
  count(n);
  return __libc_realloc(p, n);
}
int posix_memalign(void** p, size_t a, size_t n) {
  count(n);
  *p = __libc_memalign(a, n);
  return *p ? 0 : 12;  // ENOMEM
}
void* aligned_alloc(size_t a, size_t n) {
  count(n);
  return __libc_memalign(a, n);
}
void* memalign(size_t a, size_t n) {
  count(n);
  return __libc_memalign(a, n);
}
}

namespace polygmap::perception {
namespace {

TEST(FrameAllocations, TheCounterSeesAllocations) {
  // The counter itself works: a vector's buffer and an OpenCV image are counted.
  g_allocations = 0;
  g_counting = true;
  std::vector<int>* v = new std::vector<int>(1000);
  cv::Mat1f m(50, 50);
  g_counting = false;
  EXPECT_GE(g_allocations.load(), 3);  // the vector object, its buffer, the image
  delete v;
}

TEST(FrameAllocations, AWarmFrameAllocatesNothing) {
  // Three different views of the stairs, the last with 40% dropouts (a dark tread's: the dropout
  // fill and the edge growth's gap steps run), in turn: after a few rounds every buffer has grown
  // to what they need, and no later frame allocates.
  const testing::BoxStairs s;
  const CameraIntrinsics K;
  testing::NoiseModel noise, dark;
  dark.dropout = 0.4;
  const Pose T1 = testing::lookingDown({0.0, 0.0, 1.2}, 50.0);
  const Pose T2 = testing::lookingDown({0.25, 0.05, 1.3}, 45.0, 0.1);
  const DepthImage f1 = testing::renderStairs(s, K, T1, noise, 1);
  const DepthImage f2 = testing::renderStairs(s, K, T2, noise, 2);
  const DepthImage f3 = testing::renderStairs(s, K, T1, dark, 3);
  PerceptionParams p;
  PlaneExtractor ex(p, K);
  PerceptionResult r;
  size_t polygons = 0;
  auto round = [&] {
    polygons = 0;
    ex.extract(f1, T1, r);
    polygons += r.polygons.size();
    ex.extract(f2, T2, r);
    polygons += r.polygons.size();
    ex.extract(f3, T1, r);
    polygons += r.polygons.size();
  };
  for (int i = 0; i < 3; ++i) round();
  ASSERT_GE(polygons, 9u) << "the frames should show treads";
  g_allocations = 0;
  g_bytes = 0;
  g_counting = true;
  for (int i = 0; i < 3; ++i) round();
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0) << g_bytes.load() << " bytes in 9 warm frames (POLYGMAP_ALLOC_TRACE=1 shows where)";
  std::printf("9 warm frames: %ld allocations, %ld bytes; %zu polygons in the last three\n", g_allocations.load(),
              g_bytes.load(), polygons);
}

}  // namespace
}  // namespace polygmap::perception
