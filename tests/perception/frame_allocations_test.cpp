// The "no heap allocation per frame once warm": heap allocations of PlaneExtractor::extract
// counted by interposing the C allocator (allocation_counter.hpp; POLYGMAP_ALLOC_TRACE=1 prints
// where each one happens).
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "polygmap/perception/plane_extractor.hpp"
#include "synthetic_stairs.hpp"

namespace polygmap::perception {
namespace {

TEST(FrameAllocations, TheCounterSeesAllocations) {
  // The counter itself works: a vector's buffer and an OpenCV image are counted.
  testing::AllocationCounter counter;
  std::vector<int>* v = new std::vector<int>(1000);
  cv::Mat1f m(50, 50);
  counter.stop();
  EXPECT_GE(counter.count(), 3);  // the vector object, its buffer, the image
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
  // One thread: on a worker pool which thread takes which band or region varies with the
  // machine's load, and a thread's scratch grows the first time it meets a larger one.
  p.threads = 1;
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
  testing::AllocationCounter counter;
  for (int i = 0; i < 3; ++i) round();
  counter.stop();
  EXPECT_EQ(counter.count(), 0) << counter.bytes() << " bytes in 9 warm frames (POLYGMAP_ALLOC_TRACE=1 shows where)";
  std::printf("9 warm frames: %ld allocations, %ld bytes; %zu polygons in the last three\n", counter.count(),
              counter.bytes(), polygons);
}

}  // namespace
}  // namespace polygmap::perception
