#include "ros/kuavo_msg.hpp"

#include <algorithm>
#include <cmath>

#include <rosbag/bag.h>

#include "polygmap/core/error.hpp"

namespace polygmap::ros1 {

KuavoMsgVersion kuavoMsgVersion(const std::string& name, const std::string& where) {
  if (name == "current") return KuavoMsgVersion::Current;
  if (name == "previous") return KuavoMsgVersion::Previous;
  if (name == "6d") return KuavoMsgVersion::SixD;
  throw InputError(where + ": must be current, previous or 6d, not '" + name + "'");
}

const char* toString(KuavoMsgVersion v) {
  switch (v) {
    case KuavoMsgVersion::Current: return "current";
    case KuavoMsgVersion::Previous: return "previous";
    case KuavoMsgVersion::SixD: return "6d";
  }
  return "?";
}

const char* kuavoTopic(KuavoMsgVersion v) {
  return v == KuavoMsgVersion::SixD ? "/humanoid_mpc_foot_pose_6d_target_trajectories"
                                    : "/humanoid_mpc_foot_pose_target_trajectories";
}

const char* kuavoPreviousDefinition() {
  static const std::string text = [] {
    std::string d = ::ros::message_traits::Definition<kuavo_msgs_previous::footPoseTargetTrajectories>::value();
    const std::string from = "MSG: kuavo_msgs_previous/", to = "MSG: kuavo_msgs/";
    for (size_t p = d.find(from); p != std::string::npos; p = d.find(from, p + to.size())) d.replace(p, from.size(), to);
    return d;
  }();
  return text.c_str();
}

namespace {

/// The fields the 4-D versions share (both generated types have the same member names).
template <class Msg>
void fillCommon(const KuavoTargets& k, double delay, Msg& m) {
  using Pose = typename decltype(m.footPoseTrajectory)::value_type;
  using Poses = typename decltype(m.additionalFootPoseTrajectory)::value_type;
  for (size_t i = 0; i < k.size(); ++i) {
    m.timeTrajectory.push_back(k.time[i] - delay);
    m.footIndexTrajectory.push_back(k.foot_index[i]);
    Pose p;
    std::copy(k.foot_pose[i].begin(), k.foot_pose[i].end(), p.footPose.begin());
    std::copy(k.torso_pose[i].begin(), k.torso_pose[i].end(), p.torsoPose.begin());
    m.footPoseTrajectory.push_back(p);
    // One (possibly empty) waypoint list per target, as the SDK's own planners send it.
    Poses w;
    for (const KuavoPose& q : k.swing_waypoints[i]) {
      Pose wp;
      std::copy(q.begin(), q.end(), wp.footPose.begin());
      w.data.push_back(wp);
    }
    m.additionalFootPoseTrajectory.push_back(w);
  }
}

template <class Msg>
KuavoTargets readCommon(const Msg& m) {
  const size_t n = m.timeTrajectory.size();
  if (m.footIndexTrajectory.size() != n || m.footPoseTrajectory.size() != n ||
      (!m.additionalFootPoseTrajectory.empty() && m.additionalFootPoseTrajectory.size() != n)) {
    throw InputError("kuavo footstep message: " + std::to_string(n) + " times but " +
                     std::to_string(m.footIndexTrajectory.size()) + " foot indices, " +
                     std::to_string(m.footPoseTrajectory.size()) + " poses, " +
                     std::to_string(m.additionalFootPoseTrajectory.size()) + " waypoint lists");
  }
  KuavoTargets k;
  k.time.assign(m.timeTrajectory.begin(), m.timeTrajectory.end());
  k.foot_index.assign(m.footIndexTrajectory.begin(), m.footIndexTrajectory.end());
  for (size_t i = 0; i < n; ++i) {
    const auto& p = m.footPoseTrajectory[i];
    k.foot_pose.push_back({p.footPose[0], p.footPose[1], p.footPose[2], p.footPose[3]});
    k.torso_pose.push_back({p.torsoPose[0], p.torsoPose[1], p.torsoPose[2], p.torsoPose[3]});
    std::vector<KuavoPose> w;
    if (!m.additionalFootPoseTrajectory.empty()) {
      for (const auto& q : m.additionalFootPoseTrajectory[i].data) w.push_back({q.footPose[0], q.footPose[1], q.footPose[2], q.footPose[3]});
    }
    k.swing_waypoints.push_back(std::move(w));
  }
  return k;
}

kuavo_msgs::footPose6D pose6(const KuavoPose& foot, const KuavoPose& torso) {
  kuavo_msgs::footPose6D p;
  p.footPose6D = {foot[0], foot[1], foot[2], foot[3], 0.0, 0.0};
  p.torsoPose6D = {torso[0], torso[1], torso[2], torso[3], 0.0, 0.0};
  return p;
}

}  // namespace

kuavo_msgs::footPoseTargetTrajectories toCurrentMsg(const KuavoTargets& k, double delay) {
  kuavo_msgs::footPoseTargetTrajectories m;
  fillCommon(k, delay, m);
  m.swingHeightTrajectory = k.swing_height;
  return m;
}

KuavoPreviousTargets toPreviousMsg(const KuavoTargets& k, double delay) {
  KuavoPreviousTargets m;
  fillCommon(k, delay, m.msg);
  return m;
}

kuavo_msgs::footPose6DTargetTrajectories toSixDMsg(const KuavoTargets& k, double delay) {
  kuavo_msgs::footPose6DTargetTrajectories m;
  for (size_t i = 0; i < k.size(); ++i) {
    m.timeTrajectory.push_back(k.time[i] - delay);
    m.footIndexTrajectory.push_back(k.foot_index[i]);
    m.footPoseTrajectory.push_back(pose6(k.foot_pose[i], k.torso_pose[i]));
    kuavo_msgs::footPoses6D w;
    for (const KuavoPose& q : k.swing_waypoints[i]) w.data.push_back(pose6(q, k.torso_pose[i]));
    m.additionalFootPoseTrajectory.push_back(w);
  }
  m.swingHeightTrajectory = k.swing_height;
  m.insertTime = 0.0;
  return m;
}

KuavoTargets targetsFromMsg(const kuavo_msgs::footPoseTargetTrajectories& m) {
  KuavoTargets k = readCommon(m);
  if (m.swingHeightTrajectory.size() != k.size() && !m.swingHeightTrajectory.empty()) {
    throw InputError("kuavo footstep message: " + std::to_string(k.size()) + " times but " +
                     std::to_string(m.swingHeightTrajectory.size()) + " swing heights");
  }
  k.swing_height.assign(m.swingHeightTrajectory.begin(), m.swingHeightTrajectory.end());
  return k;
}

KuavoTargets targetsFromMsg(const KuavoPreviousTargets& m) { return readCommon(m.msg); }

KuavoTargets targetsFromMsg(const kuavo_msgs::footPose6DTargetTrajectories& m) {
  const size_t n = m.timeTrajectory.size();
  if (m.footIndexTrajectory.size() != n || m.footPoseTrajectory.size() != n ||
      (!m.additionalFootPoseTrajectory.empty() && m.additionalFootPoseTrajectory.size() != n) ||
      (!m.swingHeightTrajectory.empty() && m.swingHeightTrajectory.size() != n)) {
    throw InputError("kuavo 6-D footstep message: the arrays' lengths disagree (" + std::to_string(n) + " times)");
  }
  KuavoTargets k;
  k.time.assign(m.timeTrajectory.begin(), m.timeTrajectory.end());
  k.foot_index.assign(m.footIndexTrajectory.begin(), m.footIndexTrajectory.end());
  auto four = [](const boost::array<double, 6>& a) { return KuavoPose{a[0], a[1], a[2], a[3]}; };
  for (size_t i = 0; i < n; ++i) {
    k.foot_pose.push_back(four(m.footPoseTrajectory[i].footPose6D));
    k.torso_pose.push_back(four(m.footPoseTrajectory[i].torsoPose6D));
    std::vector<KuavoPose> w;
    if (!m.additionalFootPoseTrajectory.empty()) {
      for (const auto& q : m.additionalFootPoseTrajectory[i].data) w.push_back(four(q.footPose6D));
    }
    k.swing_waypoints.push_back(std::move(w));
  }
  k.swing_height.assign(m.swingHeightTrajectory.begin(), m.swingHeightTrajectory.end());
  return k;
}

std::optional<double> kuavoPublishDelay(double plan_start, double now, double max_delay) {
  const double d = now - plan_start;
  if (!std::isfinite(d) || std::abs(d) > max_delay) return std::nullopt;
  return std::max(d, 0.0);
}

KuavoTargetsPublisher::KuavoTargetsPublisher(::ros::NodeHandle& nh, const std::string& topic, KuavoMsgVersion version,
                                             uint32_t queue)
    : version_(version) {
  switch (version) {
    case KuavoMsgVersion::Current: pub_ = nh.advertise<kuavo_msgs::footPoseTargetTrajectories>(topic, queue); break;
    case KuavoMsgVersion::Previous: pub_ = nh.advertise<KuavoPreviousTargets>(topic, queue); break;
    case KuavoMsgVersion::SixD: pub_ = nh.advertise<kuavo_msgs::footPose6DTargetTrajectories>(topic, queue); break;
  }
}

void KuavoTargetsPublisher::publish(const KuavoTargets& k, double delay) const {
  switch (version_) {
    case KuavoMsgVersion::Current: pub_.publish(toCurrentMsg(k, delay)); break;
    case KuavoMsgVersion::Previous: pub_.publish(toPreviousMsg(k, delay)); break;
    case KuavoMsgVersion::SixD: pub_.publish(toSixDMsg(k, delay)); break;
  }
}

void writeKuavoTargets(rosbag::Bag& bag, const std::string& topic, const ::ros::Time& t, const KuavoTargets& k,
                       KuavoMsgVersion version) {
  switch (version) {
    case KuavoMsgVersion::Current: bag.write(topic, t, toCurrentMsg(k)); break;
    case KuavoMsgVersion::Previous: bag.write(topic, t, toPreviousMsg(k)); break;
    case KuavoMsgVersion::SixD: bag.write(topic, t, toSixDMsg(k)); break;
  }
}

}  // namespace polygmap::ros1
