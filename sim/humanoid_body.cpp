#include "sim/humanoid_body.hpp"

#include <cstdio>
#include <sstream>

#include "sim/mujoco_world.hpp"

namespace polygmap::sim {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

std::string vec(double a, double b, double c) { return num(a) + " " + num(b) + " " + num(c); }

// The foot box starts this far above the sole (no z-fighting with the tread it stands on).
constexpr double kFootBottom = 0.002;
constexpr const char* kRgba = "0.55 0.57 0.6 1";
constexpr const char* kGeomFlags = "contype=\"0\" conaffinity=\"0\" group=\"1\"";

}  // namespace

HumanoidBody::HumanoidBody(const HumanoidDimensions& dims) : dims_(dims), kin_(dims) {
  names_ = {"robot_pelvis", "robot_l_thigh", "robot_l_shank", "robot_l_foot",
            "robot_r_thigh", "robot_r_shank", "robot_r_foot"};
}

std::string HumanoidBody::mjcf() const {
  std::ostringstream os;
  const double w = 0.5 * dims_.hip_spacing + 0.05;
  os << "<body name=\"robot_pelvis\" mocap=\"true\">\n"
     << "  <geom name=\"robot_pelvis_geom\" type=\"box\" size=\"" << vec(0.08, w, 0.08) << "\" rgba=\"" << kRgba << "\" "
     << kGeomFlags << "/>\n"
     << "  <geom name=\"robot_torso_geom\" type=\"box\" pos=\"" << vec(0.0, 0.0, 0.23) << "\" size=\""
     << vec(0.08, 0.15, 0.15) << "\" rgba=\"" << kRgba << "\" " << kGeomFlags << "/>\n"
     << "</body>\n";
  const FootGeometry& f = dims_.foot;
  for (const char* s : {"l", "r"}) {
    const std::string p = std::string("robot_") + s;
    os << "<body name=\"" << p << "_thigh\" mocap=\"true\">\n"
       << "  <geom name=\"" << p << "_thigh_geom\" type=\"capsule\" fromto=\"" << vec(0, 0, 0) << " "
       << vec(0, 0, -dims_.thigh) << "\" size=\"" << num(dims_.body.thigh_radius) << "\" rgba=\"" << kRgba << "\" " << kGeomFlags << "/>\n"
       << "</body>\n"
       << "<body name=\"" << p << "_shank\" mocap=\"true\">\n"
       << "  <geom name=\"" << p << "_shank_geom\" type=\"capsule\" fromto=\"" << vec(0, 0, 0) << " "
       << vec(0, 0, -dims_.shank) << "\" size=\"" << num(dims_.body.shank_radius) << "\" rgba=\"" << kRgba << "\" " << kGeomFlags << "/>\n"
       << "</body>\n"
       << "<body name=\"" << p << "_foot\" mocap=\"true\">\n"
       << "  <geom name=\"" << p << "_foot_geom\" type=\"box\" pos=\""
       << vec(0.5 * (f.ankle_to_toe - f.ankleToHeel()), 0.0, 0.5 * (kFootBottom + dims_.body.foot_top)) << "\" size=\""
       << vec(0.5 * f.length, 0.5 * f.width, 0.5 * (dims_.body.foot_top - kFootBottom)) << "\" rgba=\"" << kRgba << "\" " << kGeomFlags << "/>\n"
       << "</body>\n";
  }
  return os.str();
}

std::vector<Pose> HumanoidBody::linkPoses(const Pose& T_world_base, const LegJointVector& q) const {
  std::vector<Pose> out{T_world_base};
  for (Side s : {Side::Left, Side::Right}) {
    const LegFrames f = kin_.legFrames(s, q.segment<6>(6 * static_cast<int>(s)));
    out.push_back(T_world_base * f.thigh);
    out.push_back(T_world_base * f.shank);
    out.push_back(T_world_base * f.sole);
  }
  return out;
}

void HumanoidBody::apply(MujocoWorld& world, const Pose& T_world_base, const LegJointVector& q) const {
  const std::vector<Pose> poses = linkPoses(T_world_base, q);
  for (size_t i = 0; i < poses.size(); ++i) world.setMocapPose(names_[i], poses[i]);
}

}  // namespace polygmap::sim
