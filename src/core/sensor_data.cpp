#include "polygmap/core/sensor_data.hpp"

#include <algorithm>

namespace polygmap {

std::optional<Pose> poseAtTime(const std::vector<StampedPose>& v, Timestamp t, double max_gap) {
  if (v.empty()) return std::nullopt;
  auto it = std::lower_bound(v.begin(), v.end(), t, [](const StampedPose& s, Timestamp x) { return s.t < x; });
  if (it == v.begin()) return t >= it->t - max_gap ? std::optional<Pose>(it->pose) : std::nullopt;
  if (it == v.end()) return t <= v.back().t + max_gap ? std::optional<Pose>(v.back().pose) : std::nullopt;
  const auto& a = *(it - 1);
  const auto& b = *it;
  if (b.t - a.t > 2 * max_gap) return std::nullopt;
  return interpolate(a.pose, b.pose, (t - a.t) / std::max(1e-12, b.t - a.t));
}

}  // namespace polygmap
