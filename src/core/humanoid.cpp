#include "polygmap/core/humanoid.hpp"

namespace polygmap {

void registerParams(const ParamRegistry::Scope& s, HumanoidDimensions& p) {
  s.add("hip_spacing", &p.hip_spacing, 0.05, 0.5, "distance between the hip joints, m (KUAVO: 0.174)");
  s.add("hip_below_base", &p.hip_below_base, 0.0, 0.3, "hip joints below the base origin, m");
  s.add("thigh", &p.thigh, 0.1, 0.8, "thigh length, hip to knee, m (KUAVO: 0.284)");
  s.add("shank", &p.shank, 0.1, 0.8, "shank length, knee to ankle, m (KUAVO: 0.346)");
  const auto f = s.scope("foot");
  f.add("length", &p.foot.length, 0.05, 0.5, "sole length, m (KUAVO: 0.26)");
  f.add("width", &p.foot.width, 0.03, 0.3, "sole width, m (KUAVO: 0.096)");
  f.add("ankle_to_toe", &p.foot.ankle_to_toe, 0.0, 0.5, "toe edge ahead of the point under the ankle, m");
  f.add("sole_height", &p.foot.sole_height, 0.0, 0.2, "ankle joint height above the sole, m (KUAVO: 0.06)");
  const auto b = s.scope("body");
  b.add("thigh_radius", &p.body.thigh_radius, 0.0, 0.3, "thigh capsule radius (self-filter, simulator), m");
  b.add("shank_radius", &p.body.shank_radius, 0.0, 0.3, "shank capsule radius (self-filter, simulator), m");
  b.add("foot_top", &p.body.foot_top, 0.0, 0.3, "the foot's top above the sole (self-filter, simulator), m");
  const auto u = s.scope("upper");
  u.add("torso_top", &p.upper.torso_top, 0.1, 1.5, "physics robot: torso box top above the base, m");
  u.add("torso_depth", &p.upper.torso_depth, 0.05, 0.5, "physics robot: torso box depth along x, m");
  u.add("torso_width", &p.upper.torso_width, 0.05, 0.8, "physics robot: torso box width along y, m");
  u.add("head_radius", &p.upper.head_radius, 0.03, 0.3, "physics robot: head sphere radius, m");
  u.add("neck", &p.upper.neck, 0.0, 0.5, "physics robot: gap between torso top and head sphere, m");
  u.add("shoulder_width", &p.upper.shoulder_width, 0.1, 1.0, "physics robot: distance between the shoulders, m");
  u.add("arm_length", &p.upper.arm_length, 0.1, 1.2, "physics robot: shoulder to hand, m");
  u.add("arm_radius", &p.upper.arm_radius, 0.01, 0.2, "physics robot: arm capsule radius, m");
  const auto m = s.scope("mass");
  m.add("pelvis", &p.mass.pelvis, 0.1, 100.0, "pelvis (base link) mass, kg");
  m.add("torso", &p.mass.torso, 0.1, 100.0, "torso mass (rigid on the pelvis), kg");
  m.add("head", &p.mass.head, 0.1, 20.0, "head mass, kg");
  m.add("arm", &p.mass.arm, 0.1, 20.0, "mass of each arm (rigid on the torso), kg");
  m.add("hip_yaw_link", &p.mass.hip_yaw_link, 0.05, 20.0, "hip yaw link mass, each leg, kg");
  m.add("hip_roll_link", &p.mass.hip_roll_link, 0.05, 20.0, "hip roll link mass, each leg, kg");
  m.add("thigh", &p.mass.thigh, 0.1, 30.0, "thigh mass, each leg, kg");
  m.add("shank", &p.mass.shank, 0.1, 30.0, "shank mass, each leg, kg");
  m.add("ankle_link", &p.mass.ankle_link, 0.05, 10.0, "ankle pitch link mass, each leg, kg");
  m.add("foot", &p.mass.foot, 0.05, 10.0, "foot mass, each leg, kg");
  const auto j = s.scope("joints");
  const std::pair<const char*, JointLimit*> joints[] = {
      {"hip_yaw", &p.joints.hip_yaw}, {"hip_roll", &p.joints.hip_roll}, {"hip_pitch", &p.joints.hip_pitch},
      {"knee", &p.joints.knee}, {"ankle_pitch", &p.joints.ankle_pitch}, {"ankle_roll", &p.joints.ankle_roll}};
  for (const auto& entry : joints) {
    const char* name = entry.first;
    JointLimit* lim = entry.second;
    const auto js = j.scope(name);
    js.add("lower", &lim->lower, -3.2, 3.2, std::string("lower limit of the ") + name + " joint (left leg; right mirrored for yaw and roll), rad");
    js.add("upper", &lim->upper, -3.2, 3.2, std::string("upper limit of the ") + name + " joint (left leg; right mirrored for yaw and roll), rad");
    js.add("max_torque", &lim->max_torque, 1.0, 2000.0, std::string("torque limit of the ") + name + " joint, N m");
    js.add("max_velocity", &lim->max_velocity, 0.1, 100.0, std::string("speed limit of the ") + name + " joint, rad/s");
    s.check([lim, name = std::string(name)] {
      return lim->lower < lim->upper ? std::string() : "robot.joints." + name + ": lower must be < upper";
    });
  }
  s.check([&p] {
    return p.foot.ankle_to_toe <= p.foot.length ? std::string()
                                                 : std::string("robot.foot.ankle_to_toe must be <= robot.foot.length");
  });
}

const JointLimit& LegJointLimits::operator[](int i) const {
  switch (i) {
    case 0: return hip_yaw;
    case 1: return hip_roll;
    case 2: return hip_pitch;
    case 3: return knee;
    case 4: return ankle_pitch;
    default: return ankle_roll;
  }
}

JointLimit LegJointLimits::forLeg(Side side, int i) const {
  JointLimit l = (*this)[i];
  const bool mirrored = i == 0 || i == 1 || i == 5;  // yaw and roll axes change sense across the sagittal plane
  if (side == Side::Right && mirrored) {
    const double lo = l.lower;
    l.lower = -l.upper;
    l.upper = -lo;
  }
  return l;
}

}  // namespace polygmap
