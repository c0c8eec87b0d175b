#pragma once
/// @file A plan as KUAVO's walking controller takes it: the content of the message
/// kuavo_msgs/footPoseTargetTrajectories (ros/kuavo_msgs), ROS-free. The one place where a
/// plan's steps become controller targets; the plan JSON's `kuavo` object (io/plan_json.hpp) and
/// the ROS messages (ros/kuavo_msg.hpp) are both written from it.

#include <array>
#include <utility>
#include <vector>

#include "polygmap/planning/footstep_planner.hpp"

namespace polygmap {

/// x, y, z (m) and yaw (rad) of a sole or the torso, in the plan's frame (the map's: the node's
/// odometry frame).
using KuavoPose = std::array<double, 4>;

/// KUAVO foot-pose targets: per step one swing entry at its touchdown (the swing foot's target,
/// index 0 = left, 1 = right) and, when the step has a weight transfer, one double-support entry
/// (index 2) at its end (torso target). All vectors have one element per entry.
struct KuavoTargets {
  std::vector<double> time;            ///< s from the plan's start (Plan: t = 0)
  std::vector<int> foot_index;         ///< 0 left, 1 right, 2 double support
  std::vector<KuavoPose> foot_pose;    ///< the swing foot's sole target (double support: the last one's)
  std::vector<KuavoPose> torso_pose;   ///< the torso after the step's weight transfer
  /// The swing foot's sole at every plan dt from lift-off to touchdown (empty for double
  /// support, and for every entry when the waypoints were not asked for).
  std::vector<std::vector<KuavoPose>> swing_waypoints;
  std::vector<double> swing_height;    ///< lift above the higher end of the swing, m (0 for double support)

  size_t size() const { return time.size(); }
};

/// The samples of plan.trajectory during step `s`'s swing, lift-off to touchdown included, as
/// indices [first, end) (first == end when the plan has no trajectory).
std::pair<size_t, size_t> swingSampleRange(const planning::Plan& plan, const planning::PlannedStep& s);

/// The targets of `plan` (its steps; none for a plan without steps). `swing_waypoints`: fill
/// KuavoTargets::swing_waypoints from the plan's sampled trajectory.
KuavoTargets kuavoTargets(const planning::Plan& plan, bool swing_waypoints);

}  // namespace polygmap
