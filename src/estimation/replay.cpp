#include "polygmap/estimation/replay.hpp"

#include <algorithm>

#include "polygmap/estimation/lio_fusion.hpp"

namespace polygmap::estimation {

std::vector<Odometry> replay(StateEstimator& est, const SensorLog& log) {
  std::vector<Odometry> out;
  out.reserve(log.imu.size());
  // LIO in arrival order (stable: equal arrivals keep measurement order).
  std::vector<const LioSample*> lio;
  for (const auto& l : log.lio) lio.push_back(&l);
  std::stable_sort(lio.begin(), lio.end(), [](const LioSample* a, const LioSample* b) { return a->t_arrival < b->t_arrival; });
  size_t j = 0, c = 0, l = 0;
  for (const auto& imu : log.imu) {
    for (; j < log.joints.size() && log.joints[j].t <= imu.t; ++j) est.addJoints(log.joints[j]);
    for (; c < log.contacts.size() && log.contacts[c].t <= imu.t; ++c) est.addContacts(log.contacts[c]);
    for (; l < lio.size() && lio[l]->t_arrival <= imu.t; ++l) est.addLio(*lio[l]);
    if (auto o = est.addImu(imu)) out.push_back(*o);
  }
  return out;
}

Pose interpolatePose(const std::vector<StampedPose>& truth, Timestamp t) {
  if (t <= truth.front().t) return truth.front().pose;
  if (t >= truth.back().t) return truth.back().pose;
  const auto it = std::lower_bound(truth.begin(), truth.end(), t, [](const StampedPose& s, Timestamp x) { return s.t < x; });
  const auto prev = std::prev(it);
  const double span = it->t - prev->t;
  return span > 0 ? interpolate(prev->pose, it->pose, (t - prev->t) / span) : it->pose;
}

namespace {
double medianRate(const std::vector<double>& t) {
  if (t.size() < 2) return 0.0;
  std::vector<double> d;
  for (size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2] > 0 ? 1.0 / d[d.size() / 2] : 0.0;
}
bool inSpan(const std::vector<StampedPose>& truth, Timestamp t) { return t >= truth.front().t && t <= truth.back().t; }
}  // namespace

OdometryEvaluation evaluate(const std::vector<Odometry>& outputs, const std::vector<LioSample>& lio,
                            const Pose& T_base_lidar, const std::vector<StampedPose>& truth, double hp) {
  OdometryEvaluation ev;
  if (truth.empty()) return ev;
  std::vector<Eigen::Vector3d> eb, ef, el;
  std::vector<double> to, tl;
  for (const auto& o : outputs) {
    if (!inSpan(truth, o.t)) continue;
    const Eigen::Vector3d p = interpolatePose(truth, o.t).translation;
    eb.push_back(o.odom_base.translation - p);
    ef.push_back(o.odom_fused.translation - p);
    to.push_back(o.t);
  }
  for (const auto& s : lio) {
    if (!inSpan(truth, s.t) || !s.T_world_lidar.translation.allFinite()) continue;
    el.push_back(lidarToBase(s.T_world_lidar, T_base_lidar).translation - interpolatePose(truth, s.t).translation);
    tl.push_back(s.t);
  }
  ev.output_rate_hz = medianRate(to);
  ev.lidar_rate_hz = medianRate(tl);
  ev.base = odometryMetrics(eb, ev.output_rate_hz, hp);
  ev.fused = odometryMetrics(ef, ev.output_rate_hz, hp);
  ev.lidar = odometryMetrics(el, ev.lidar_rate_hz, hp);
  return ev;
}

}  // namespace polygmap::estimation
