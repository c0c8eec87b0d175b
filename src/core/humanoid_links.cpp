#include "polygmap/core/humanoid_links.hpp"

#include <algorithm>

namespace polygmap {

Eigen::Vector3d boxInertia(double m, const Eigen::Vector3d& s) {
  return m / 12.0 * Eigen::Vector3d(s.y() * s.y() + s.z() * s.z(), s.x() * s.x() + s.z() * s.z(), s.x() * s.x() + s.y() * s.y());
}

Eigen::Vector3d cylinderInertia(double m, double r, double l) {
  const double t = m * (3.0 * r * r + l * l) / 12.0;
  return {t, t, 0.5 * m * r * r};
}

Eigen::Vector3d sphereInertia(double m, double r) { return Eigen::Vector3d::Constant(0.4 * m * r * r); }

std::vector<LinkInertial> humanoidLinks(const HumanoidDimensions& d) {
  const LinkMasses& m = d.mass;
  const UpperBodyShape& u = d.upper;
  const FootGeometry& f = d.foot;
  std::vector<LinkInertial> links;
  const Eigen::Vector3d pelvis_size(0.16, d.hip_spacing + 0.1, 0.16);
  links.push_back({"pelvis", m.pelvis, Eigen::Vector3d::Zero(), boxInertia(m.pelvis, pelvis_size)});
  const double torso_h = u.torso_top - 0.08;
  links.push_back({"torso", m.torso, Eigen::Vector3d(0, 0, 0.08 + 0.5 * torso_h),
                   boxInertia(m.torso, Eigen::Vector3d(u.torso_depth, u.torso_width, torso_h))});
  links.push_back({"head", m.head, Eigen::Vector3d(0, 0, u.torso_top + u.neck + u.head_radius), sphereInertia(m.head, u.head_radius)});
  for (double s : {1.0, -1.0}) {
    links.push_back({s > 0 ? "l_arm" : "r_arm", m.arm,
                     Eigen::Vector3d(0, s * 0.5 * u.shoulder_width, u.torso_top - 0.05 - 0.5 * u.arm_length),
                     cylinderInertia(m.arm, u.arm_radius, u.arm_length)});
  }
  for (const char* p : {"l_", "r_"}) {
    const std::string s = p;
    links.push_back({s + "hip_yaw_link", m.hip_yaw_link, Eigen::Vector3d::Zero(), sphereInertia(m.hip_yaw_link, 0.05)});
    links.push_back({s + "hip_roll_link", m.hip_roll_link, Eigen::Vector3d::Zero(), sphereInertia(m.hip_roll_link, 0.05)});
    links.push_back({s + "thigh", m.thigh, Eigen::Vector3d(0, 0, -0.5 * d.thigh), cylinderInertia(m.thigh, d.body.thigh_radius, d.thigh)});
    links.push_back({s + "shank", m.shank, Eigen::Vector3d(0, 0, -0.5 * d.shank), cylinderInertia(m.shank, d.body.shank_radius, d.shank)});
    links.push_back({s + "ankle_link", m.ankle_link, Eigen::Vector3d::Zero(), sphereInertia(m.ankle_link, 0.03)});
    const double top = std::max(d.body.foot_top, 0.01);
    links.push_back({s + "foot", m.foot, Eigen::Vector3d(f.ankle_to_toe - 0.5 * f.length, 0, -f.sole_height + 0.5 * top),
                     boxInertia(m.foot, Eigen::Vector3d(f.length, f.width, top))});
  }
  return links;
}

double humanoidMass(const HumanoidDimensions& d) {
  double total = 0.0;
  for (const auto& l : humanoidLinks(d)) total += l.mass;
  return total;
}

}  // namespace polygmap
