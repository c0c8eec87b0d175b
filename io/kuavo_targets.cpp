#include "io/kuavo_targets.hpp"

#include <algorithm>
#include <cmath>

namespace polygmap {

namespace {

KuavoPose pose(const Eigen::Vector3d& p, double yaw) { return {p.x(), p.y(), p.z(), yaw}; }
KuavoPose pose(const planning::TorsoPose& t) { return pose(t.position, t.yaw); }

std::vector<KuavoPose> swingSamples(const planning::Plan& plan, const planning::PlannedStep& s) {
  std::vector<KuavoPose> out;
  const auto [first, end] = swingSampleRange(plan, s);
  const bool left = s.footstep.side == Side::Left;
  for (size_t i = first; i < end; ++i) {
    const auto& smp = plan.trajectory[i];
    out.push_back(left ? pose(smp.left, smp.left_yaw) : pose(smp.right, smp.right_yaw));
  }
  return out;
}

}  // namespace

std::pair<size_t, size_t> swingSampleRange(const planning::Plan& plan, const planning::PlannedStep& s) {
  if (plan.trajectory.empty() || !(plan.dt > 0)) return {0, 0};
  const long n = static_cast<long>(plan.trajectory.size());
  const long first = std::clamp(std::lround(s.footstep.t_liftoff / plan.dt), 0L, n);
  const long end = std::clamp(std::lround(s.footstep.t_touchdown / plan.dt) + 1, first, n);
  return {static_cast<size_t>(first), static_cast<size_t>(end)};
}

KuavoTargets kuavoTargets(const planning::Plan& plan, bool swing_waypoints) {
  KuavoTargets k;
  auto add = [&k](double t, int index, const KuavoPose& foot, const KuavoPose& torso, std::vector<KuavoPose> wp, double lift) {
    k.time.push_back(t);
    k.foot_index.push_back(index);
    k.foot_pose.push_back(foot);
    k.torso_pose.push_back(torso);
    k.swing_waypoints.push_back(std::move(wp));
    k.swing_height.push_back(lift);
  };
  for (const auto& s : plan.steps) {
    const KuavoPose foot = pose(s.footstep.position, s.footstep.yaw);
    add(s.footstep.t_touchdown, static_cast<int>(s.footstep.side), foot, pose(s.torso),
        swing_waypoints ? swingSamples(plan, s) : std::vector<KuavoPose>(), s.swing.lift);
    if (s.t_transfer > 0) add(s.footstep.t_touchdown + s.t_transfer, 2, foot, pose(s.torso), {}, 0.0);
  }
  return k;
}

}  // namespace polygmap
