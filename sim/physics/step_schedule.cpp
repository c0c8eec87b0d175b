#include "sim/physics/step_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {
namespace {

double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

Pose toCtrl(const Pose& T, const KuavoPose& p) {
  const Eigen::Vector3d x = T * Eigen::Vector3d(p[0], p[1], p[2]);
  return Pose::fromXYZYaw(x.x(), x.y(), x.z(), wrapAngle(p[3] + T.yaw()));
}

bool finite4(const KuavoPose& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && std::isfinite(p[3]); }

}  // namespace

Eigen::Vector2d soleCentreXY(const FootGeometry& foot, const Pose& sole) {
  return (sole * Eigen::Vector3d(foot.ankle_to_toe - 0.5 * foot.length, 0, 0)).head<2>();
}

StepSchedule::StepSchedule(const KuavoTargets& m, const Pose& T, const std::array<Pose, 2>& feet,
                           const Pose& torso0, const Eigen::Vector2d& zmp0, double t_start, double hold, const FootGeometry& foot)
    : t_start_(t_start) {
  const size_t n = m.time.size();
  if (m.foot_index.size() != n || m.foot_pose.size() != n || m.torso_pose.size() != n || m.swing_height.size() != n ||
      (!m.swing_waypoints.empty() && m.swing_waypoints.size() != n)) {
    throw InputError("footstep message: its arrays differ in length");
  }
  if (!T.isFinite() || !zmp0.allFinite() || !torso0.isFinite() || !std::isfinite(t_start)) {
    throw InputError("footstep message: non-finite frame or start state");
  }
  double t_prev = 0.0;
  std::array<Pose, 2> cur = feet;
  zmp_keys_.push_back({t_start, zmp0});
  if (hold > 0) zmp_keys_.push_back({std::min(t_start + hold, 0.0), zmp0});
  torso_keys_.push_back({t_start, torso0.translation, torso0.yaw()});
  for (size_t k = 0; k < n; ++k) {
    const double t = m.time[k];
    const std::string where = "footstep message: entry " + std::to_string(k);
    if (!std::isfinite(t) || t < t_prev - 1e-9 || (k > 0 && t <= m.time[k - 1])) throw InputError(where + ": time not increasing");
    if (!finite4(m.foot_pose[k]) || !finite4(m.torso_pose[k]) || !std::isfinite(m.swing_height[k])) {
      throw InputError(where + ": non-finite pose");
    }
    const Pose torso = toCtrl(T, m.torso_pose[k]);
    torso_keys_.push_back({t, torso.translation, torso.yaw()});
    const int idx = m.foot_index[k];
    if (idx == 2) {
      if (!swings_.empty()) swings_.back().t_done = t;
    } else if (idx == 0 || idx == 1) {
      ScheduledSwing s;
      s.entry = static_cast<int>(k);
      s.side = static_cast<Side>(idx);
      s.t_lift = t_prev;
      s.t_touch = t;
      s.t_done = t;
      s.target = toCtrl(T, m.foot_pose[k]);
      s.torso = torso;
      s.swing_height = m.swing_height[k];
      if (!m.swing_waypoints.empty()) {
        for (const auto& w : m.swing_waypoints[k]) {
          if (!finite4(w)) throw InputError(where + ": non-finite waypoint");
          const Pose p = toCtrl(T, w);
          s.waypoints.emplace_back(p.translation.x(), p.translation.y(), p.translation.z(), p.yaw());
        }
      }
      // The stance foot's sole centre carries the ZMP through the swing.
      const Eigen::Vector2d c = soleCentreXY(foot, cur[1 - idx]);
      zmp_keys_.push_back({s.t_lift, c});
      zmp_keys_.push_back({s.t_touch, c});
      cur[idx] = s.target;
      swings_.push_back(std::move(s));
    } else {
      throw InputError(where + ": foot index " + std::to_string(idx) + " (expected 0, 1 or 2)");
    }
    t_prev = t;
  }
  t_end_ = t_prev;
  // After the last entry the ZMP goes to the middle of the feet; a message without swings (a
  // stop) moves it there over kStopShift after the hold.
  const double t_final = swings_.empty() ? t_start + hold + kStopShift : std::max(t_end_, swings_.back().t_touch + 0.2);
  zmp_keys_.push_back({t_final, 0.5 * (soleCentreXY(foot, cur[0]) + soleCentreXY(foot, cur[1]))});
}

Eigen::Vector2d StepSchedule::zmp(double t) const {
  if (zmp_keys_.empty()) return Eigen::Vector2d::Zero();
  if (t <= zmp_keys_.front().first) return zmp_keys_.front().second;
  for (size_t i = 1; i < zmp_keys_.size(); ++i) {
    const auto& [t1, p1] = zmp_keys_[i];
    if (t < t1) {
      const auto& [t0, p0] = zmp_keys_[i - 1];
      const double u = t1 > t0 ? (t - t0) / (t1 - t0) : 1.0;
      return p0 + u * (p1 - p0);
    }
  }
  return zmp_keys_.back().second;
}

void StepSchedule::torso(double t, Eigen::Vector3d& position, double& yaw, Eigen::Vector3d* velocity,
                         Eigen::Vector3d* acceleration) const {
  if (velocity) velocity->setZero();
  if (acceleration) acceleration->setZero();
  if (torso_keys_.empty()) return;
  if (t <= torso_keys_.front().t) {
    position = torso_keys_.front().p;
    yaw = torso_keys_.front().yaw;
    return;
  }
  for (size_t i = 1; i < torso_keys_.size(); ++i) {
    const TorsoKey& b = torso_keys_[i];
    if (t < b.t) {
      const TorsoKey& a = torso_keys_[i - 1];
      const double T = b.t - a.t;
      const double u = T > 0 ? (t - a.t) / T : 1.0;
      // s = 3u^2 - 2u^3, s' = 6u(1 - u) / T, s'' = (6 - 12u) / T^2.
      const double sm = u * u * (3.0 - 2.0 * u);
      position = a.p + sm * (b.p - a.p);
      yaw = a.yaw + sm * wrapAngle(b.yaw - a.yaw);
      if (T > 0 && velocity) *velocity = 6.0 * u * (1.0 - u) / T * (b.p - a.p);
      if (T > 0 && acceleration) *acceleration = (6.0 - 12.0 * u) / (T * T) * (b.p - a.p);
      return;
    }
  }
  position = torso_keys_.back().p;
  yaw = torso_keys_.back().yaw;
}

const ScheduledSwing* StepSchedule::swingAt(double t) const {
  for (const auto& s : swings_) {
    if (t >= s.t_lift && t < s.t_touch) return &s;
  }
  return nullptr;
}

Pose StepSchedule::swingPose(const ScheduledSwing& s, const Pose& start, double t) const {
  const double T = s.t_touch - s.t_lift;
  const double u = T > 0 ? std::clamp((t - s.t_lift) / T, 0.0, 1.0) : 1.0;
  const Eigen::Vector3d p0 = start.translation, p1 = s.target.translation;
  const double yaw0 = start.yaw(), dyaw = wrapAngle(s.target.yaw() - yaw0);
  if (s.waypoints.size() >= 2) {
    // Catmull-Rom through the waypoints (uniform in time), then shifted onto the actual ends.
    const int n = static_cast<int>(s.waypoints.size());
    const double f = u * (n - 1);
    const int i = std::min(static_cast<int>(f), n - 2);
    const double a = f - i;
    auto W = [&](int j) {
      Eigen::Vector4d w = s.waypoints[static_cast<size_t>(std::clamp(j, 0, n - 1))];
      w[3] = yaw0 + wrapAngle(w[3] - yaw0);
      return w;
    };
    const Eigen::Vector4d w0 = W(i - 1), w1 = W(i), w2 = W(i + 1), w3 = W(i + 2);
    const double a2 = a * a, a3 = a2 * a;
    const Eigen::Vector4d w = 0.5 * ((2.0 * w1) + (-w0 + w2) * a + (2.0 * w0 - 5.0 * w1 + 4.0 * w2 - w3) * a2 +
                                     (-w0 + 3.0 * w1 - 3.0 * w2 + w3) * a3);
    const Eigen::Vector4d first = W(0), last = W(n - 1);
    const double sb = smoothstep(u);
    Eigen::Vector3d p = w.head<3>() + (1.0 - sb) * (p0 - first.head<3>()) + sb * (p1 - last.head<3>());
    const double yaw = w[3] + (1.0 - sb) * wrapAngle(yaw0 - first[3]) + sb * wrapAngle(s.target.yaw() - last[3]);
    return Pose::fromXYZYaw(p.x(), p.y(), p.z(), yaw);
  }
  // The paper's profile: sine up to the apex over the first half, cosine down over the second.
  const double apex = std::max(p0.z(), p1.z()) + s.swing_height;
  const double z = u < 0.5 ? p0.z() + (apex - p0.z()) * std::sin(M_PI * u) : p1.z() + (apex - p1.z()) * std::sin(M_PI * u);
  const double h = smoothstep(u);
  const Eigen::Vector2d xy = p0.head<2>() + h * (p1.head<2>() - p0.head<2>());
  return Pose::fromXYZYaw(xy.x(), xy.y(), z, yaw0 + h * dyaw);
}

}  // namespace polygmap::sim
