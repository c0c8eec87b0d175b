// Polygon map update cost per frame against map size (50 / 200 / 1000 polygons).
// Each frame re-observes the 10 map polygons around a robot position that moves through the
// map (outlines jittered by 5 mm, heights by 2 mm), with the far-behind sweep active.
// BM_MapUpdate: polygons only. BM_MapUpdateWithView: with the frame's depth image as the
// pipeline passes it (a 640x480 camera 1.22 m up, pitched down 50 deg, rendered analytically:
// the treads' tops and the floor), which turns on the per-cell visibility vote and the
// see-through test. BM_MapUpdateWithViewAndFloor: also the floor in front of the robot, 3 x 2.5 m
// with a ragged far edge (every 2 cm, +-3 cm: what perception's floor outline looks like at
// range), which merges across frames into one large map polygon — in the closed loop the floor's
// raster grows to metres across (6.6 x 5.6 m on stairs_10), the bulk of a frame's map time. Its
// depth carries the sensor's axial noise (sigma = 1 mm + 1.2 mm/m^2 z^2, the view tells the map
// so): BM_MapUpdateWithViewAndFloor votes with the default noise margins,
// BM_MapUpdateWithViewAndFloorFixedMargins with mapping.vote.noise_sigmas 0 (the fixed 12 / 6 mm
// margins alone), under which the far floor's consensus dithers.
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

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

// The camera of the robot standing at T_world_base (optical frame: x right, y down, z forward).
Pose cameraAt(const Pose& T_world_base) {
  const double th = 50.0 * M_PI / 180.0;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0.0, -1.0, 0.0);
  R.col(2) = Eigen::Vector3d(std::cos(th), 0.0, -std::sin(th));
  R.col(1) = R.col(2).cross(R.col(0));
  Pose T_base_cam;
  T_base_cam.rotation = Eigen::Quaterniond(R);
  T_base_cam.translation = Eigen::Vector3d(0.1, 0.0, 0.42);
  return T_world_base * T_base_cam;
}

// Depth of the nearest tread top or floor (z = 0) along each pixel's ray, 0 beyond 4 m.
DepthImage render(const std::vector<Tread>& treads, const Pose& T_wc, const CameraIntrinsics& K) {
  DepthImage d;
  d.depth = cv::Mat1f(K.height, K.width, 0.0f);
  const Eigen::Matrix3d R = T_wc.R();
  const Eigen::Vector3d c = T_wc.translation;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d r = R * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);  // camera z = 1
      if (!(r.z() < 0.0)) continue;
      double best = -c.z() / r.z();  // the floor
      for (const Tread& t : treads) {
        const double s = (t.z - c.z()) / r.z();
        if (!(s > 0.0 && s < best)) continue;
        const Eigen::Vector3d p = c + s * r;
        if (p.x() >= t.ring[0].x() && p.x() <= t.ring[1].x() && p.y() >= t.ring[0].y() && p.y() <= t.ring[2].y()) best = s;
      }
      if (best <= 4.0) d.depth(v, u) = static_cast<float>(best);
    }
  return d;
}

// The floor ahead of a robot at (x, y): [x - 0.3, x + 2.7] x [y - 1.25, y + 1.25] at z = 0, its
// far edge ragged.
Polygon3 floorAhead(double x, double y, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Polygon3 p;
  p.vertices.emplace_back(x - 0.3, y - 1.25, 0.0);
  for (double t = y - 1.25; t <= y + 1.25; t += 0.02) p.vertices.emplace_back(x + 2.7 + 0.03 * u(rng), t, 0.0);
  p.vertices.emplace_back(x - 0.3, y + 1.25, 0.0);
  p.normal = Eigen::Vector3d::UnitZ();
  p.offset = 0.0;
  return p;
}

// The sensor's axial noise model, sigma(z) = a + b z^2 (the simulated camera's nominal one).
constexpr double kNoiseA = 0.001, kNoiseB = 0.0012;

void addNoise(DepthImage& d, std::mt19937& rng) {
  std::normal_distribution<float> unit(0.0f, 1.0f);
  for (int v = 0; v < d.depth.rows; ++v)
    for (int u = 0; u < d.depth.cols; ++u) {
      float& z = d.depth(v, u);
      if (z > 0.0f) z += static_cast<float>(kNoiseA + kNoiseB * z * z) * unit(rng);
    }
}

void runUpdate(benchmark::State& state, bool with_view, bool with_floor = false, double noise_sigmas = 3.0) {
  cv::setNumThreads(0);  // one thread, as perception_frame_bench: OpenCV's parallel loops run sequentially
  const int n = static_cast<int>(state.range(0));
  MapParams params;
  params.drop_radius = 1000.0;  // keep the map size fixed while still paying for the sweep
  params.vote_noise_sigmas = noise_sigmas;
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
  // With views: 16 distinct flights' images (rendering all of 1000 polygons' would take a while).
  const int cycle = with_view ? std::min(flights, 16) : flights;
  const CameraIntrinsics K{};
  static std::vector<DepthImage> images;  // outlive the frames' views
  images.clear();
  images.reserve(64);
  for (int k = 0; k < 64; ++k) {
    MapFrame f;
    const int fl = k % cycle;
    for (int s = 0; s < 10 && fl * 10 + s < n; ++s) f.polygons.push_back(observe(treads[fl * 10 + s], rng));
    const auto& c = treads[fl * 10].ring[0];
    f.T_world_base = Pose::fromXYZYaw(c.x() - 0.5, c.y() + 0.5, 0.8, 0.0);
    if (with_floor) f.polygons.push_back(floorAhead(c.x() - 0.5, c.y() + 0.5, rng));
    if (with_view) {
      if (k < cycle) {
        images.push_back(render(treads, cameraAt(*f.T_world_base), K));
        if (with_floor) addNoise(images.back(), rng);
      }
      DepthView view;
      view.T_world_cam = cameraAt(*f.T_world_base);
      view.intrinsics = K;
      view.depth = &images[fl];
      if (with_floor) view.noise_sigma_a = kNoiseA, view.noise_sigma_b = kNoiseB;
      f.view = view;
    }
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
  state.counters["frame_polygons"] = with_floor ? 11 : 10;
  size_t most = 0;  // the largest outline (the floor's, when there is one)
  for (const auto& [id, m] : map.entries()) most = std::max(most, m.outline.size());
  state.counters["max_outline_vertices"] = static_cast<double>(most);
}

void BM_MapUpdate(benchmark::State& state) { runUpdate(state, false); }
void BM_MapUpdateWithView(benchmark::State& state) { runUpdate(state, true); }
void BM_MapUpdateWithViewAndFloor(benchmark::State& state) { runUpdate(state, true, true); }
void BM_MapUpdateWithViewAndFloorFixedMargins(benchmark::State& state) { runUpdate(state, true, true, 0.0); }

}  // namespace

BENCHMARK(BM_MapUpdate)->Arg(50)->Arg(200)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MapUpdateWithView)->Arg(50)->Arg(200)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MapUpdateWithViewAndFloor)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MapUpdateWithViewAndFloorFixedMargins)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
