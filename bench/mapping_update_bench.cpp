// Polygon map update cost per frame against map size (50 / 200 / 1000 polygons).
// Each frame re-observes the 10 map polygons around a robot position that moves through the
// map (outlines jittered by 5 mm, heights by 2 mm), with the far-behind sweep active.
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>

#include "polygmap/mapping/polygon_map.hpp"

using namespace polygmap;
using namespace polygmap::mapping;

namespace {

struct Tread {
  Ring2 ring;
  double z;
};

// n treads (0.3 x 1.0 m, rise 0.1 m, flights of 10) laid out in rows of flights 2 m apart.
std::vector<Tread> layout(int n) {
  std::vector<Tread> t;
  for (int i = 0; i < n; ++i) {
    const int flight = i / 10, step = i % 10;
    const double x0 = 4.0 * (flight % 8) + 0.3 * step, y0 = 2.0 * (flight / 8);
    t.push_back({{{x0, y0}, {x0 + 0.3, y0}, {x0 + 0.3, y0 + 1.0}, {x0, y0 + 1.0}}, 0.1 * step});
  }
  return t;
}

Polygon3 observe(const Tread& t, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Polygon3 p;
  const double z = t.z + 0.002 * u(rng);
  for (const auto& v : t.ring) p.vertices.emplace_back(v.x() + 0.005 * u(rng), v.y() + 0.005 * u(rng), z);
  p.normal = Eigen::Vector3d::UnitZ();
  p.offset = z;
  return p;
}

void BM_MapUpdate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  MapParams params;
  params.drop_radius = 1000.0;  // keep the map size fixed while still paying for the sweep
  PolygonMap map(params);
  std::mt19937 rng(7);
  const auto treads = layout(n);
  double t = 0.0;
  for (int rep = 0; rep < 3; ++rep) {  // build and confirm the whole map
    MapFrame f;
    f.stamp = t += 0.1;
    for (const auto& tr : treads) f.polygons.push_back(observe(tr, rng));
    map.addFrame(f);
  }
  // Pre-generated frames: 10 consecutive treads (one flight), cycling over the flights.
  std::vector<MapFrame> frames;
  const int flights = std::max(1, n / 10);
  for (int k = 0; k < 64; ++k) {
    MapFrame f;
    const int fl = k % flights;
    for (int s = 0; s < 10 && fl * 10 + s < n; ++s) f.polygons.push_back(observe(treads[fl * 10 + s], rng));
    const auto& c = treads[fl * 10].ring[0];
    f.T_world_base = Pose::fromXYZYaw(c.x() - 0.5, c.y() + 0.5, 0.8, 0.0);
    frames.push_back(std::move(f));
  }
  size_t k = 0;
  for (auto _ : state) {
    MapFrame& f = frames[k++ % frames.size()];
    f.stamp = t += 1.0 / 30.0;
    auto s = map.addFrame(f);
    benchmark::DoNotOptimize(s);
  }
  state.counters["map_polygons"] = static_cast<double>(map.size());
  state.counters["frame_polygons"] = 10;
}

}  // namespace

BENCHMARK(BM_MapUpdate)->Arg(50)->Arg(200)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
