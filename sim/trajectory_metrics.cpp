#include "sim/trajectory_metrics.hpp"

#include <algorithm>

namespace polygmap::sim {

std::optional<TrajectoryMetrics> trajectoryMetrics(const std::vector<TrajectoryRow>& rows) {
  if (rows.size() < 2) return std::nullopt;
  std::vector<double> dt;
  dt.reserve(rows.size() - 1);
  for (size_t k = 1; k < rows.size(); ++k) dt.push_back(rows[k].t - rows[k - 1].t);
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  const double step = dt[dt.size() / 2];
  if (!(step > 0.0)) return std::nullopt;
  std::vector<Eigen::Vector3d> eb, el, ef;
  for (const TrajectoryRow& r : rows) {
    eb.push_back(r.odom_base.translation - r.true_base.translation);
    ef.push_back(r.odom_fused.translation - r.true_base.translation);
    if (r.has_lidar) el.push_back(r.odom_lidar.translation - r.true_base.translation);
  }
  TrajectoryMetrics m;
  m.rate_hz = 1.0 / step;
  m.base = estimation::odometryMetrics(eb, m.rate_hz);
  m.lidar = estimation::odometryMetrics(el, m.rate_hz);
  m.fused = estimation::odometryMetrics(ef, m.rate_hz);
  return m;
}

}  // namespace polygmap::sim
