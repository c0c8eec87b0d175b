#include "polygmap/estimation/urdf_leg_kinematics.hpp"

#include <console_bridge/console.h>

#include <algorithm>
#include <array>
#include <iomanip>
#include <sstream>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <urdf_parser/urdf_parser.h>

#include "polygmap/core/error.hpp"
#include "polygmap/core/humanoid_links.hpp"

namespace polygmap::estimation {

std::vector<std::string> splitNames(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    const auto b = item.find_first_not_of(" \t\n");
    const auto e = item.find_last_not_of(" \t\n");
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
  }
  return out;
}

namespace {

KDL::Frame toKdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

// The URDF joint as a KDL segment ending at the joint's child link (what kdl_parser does: the
// joint axis is expressed in the parent frame and passes through the joint origin).
KDL::Segment toSegment(const urdf::Joint& j) {
  const KDL::Frame F = toKdl(j.parent_to_joint_origin_transform);
  const KDL::Vector axis(j.axis.x, j.axis.y, j.axis.z);
  switch (j.type) {
    case urdf::Joint::FIXED: return KDL::Segment(j.child_link_name, KDL::Joint(j.name, KDL::Joint::None), F);
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Segment(j.child_link_name, KDL::Joint(j.name, F.p, F.M * axis, KDL::Joint::RotAxis), F);
    case urdf::Joint::PRISMATIC:
      return KDL::Segment(j.child_link_name, KDL::Joint(j.name, F.p, F.M * axis, KDL::Joint::TransAxis), F);
    default: throw InputError("URDF joint '" + j.name + "': floating/planar joints are not supported on a leg chain");
  }
}

}  // namespace

struct UrdfLegKinematics::Impl {
  struct ContactChain {
    KDL::Chain chain;
    std::vector<int> joint_index;  // chain joint -> index in LegJointVector
    std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
    std::unique_ptr<KDL::ChainJntToJacSolver> jac;
    mutable KDL::JntArray q;
    mutable KDL::Jacobian J;
  };
  urdf::ModelInterfaceSharedPtr model;
  std::string base;
  std::vector<std::string> joints;
  std::array<ContactChain, kNumContacts> chains;

  // The chain from the base link to `tip`, walking parent joints up the tree.
  KDL::Chain chainTo(const std::string& tip, std::vector<std::string>* joint_names) const {
    std::vector<urdf::JointConstSharedPtr> path;
    urdf::LinkConstSharedPtr link = model->getLink(tip);
    if (!link) throw InputError("URDF: no link named '" + tip + "'");
    while (link->name != base) {
      const urdf::JointConstSharedPtr j = link->parent_joint;
      if (!j) throw InputError("URDF: link '" + tip + "' is not below the base frame '" + base + "'");
      path.push_back(j);
      link = model->getLink(j->parent_link_name);
      if (!link) throw InputError("URDF: joint '" + j->name + "' has no parent link");
    }
    std::reverse(path.begin(), path.end());
    KDL::Chain chain;
    for (const auto& j : path) {
      chain.addSegment(toSegment(*j));
      if (j->type != urdf::Joint::FIXED && joint_names) joint_names->push_back(j->name);
    }
    return chain;
  }
};

UrdfLegKinematics::UrdfLegKinematics(const std::string& xml, const std::string& base_frame,
                                     const std::vector<std::string>& contact_frames,
                                     const std::vector<std::string>& joint_names)
    : impl_(std::make_unique<Impl>()) {
  if (contact_frames.size() != static_cast<size_t>(kNumContacts)) {
    throw InputError("URDF kinematics: expected 8 contact frames, got " + std::to_string(contact_frames.size()));
  }
  if (joint_names.size() != static_cast<size_t>(kNumLegJoints)) {
    throw InputError("URDF kinematics: expected 12 joint names, got " + std::to_string(joint_names.size()));
  }
  {
    // urdfdom reports what it could not parse on stderr, over several lines, before returning
    // null: quiet while parsing, the one-line error below says it.
    const console_bridge::LogLevel level = console_bridge::getLogLevel();
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
    impl_->model = urdf::parseURDF(xml);
    console_bridge::setLogLevel(level);
  }
  if (!impl_->model) throw InputError("not a URDF robot description (no <robot> element that parses)");
  impl_->base = base_frame;
  impl_->joints = joint_names;
  if (!impl_->model->getLink(base_frame)) throw InputError("URDF: no base link named '" + base_frame + "'");
  for (const auto& jn : joint_names) {
    if (!impl_->model->getJoint(jn)) throw InputError("URDF: no joint named '" + jn + "'");
  }
  for (int i = 0; i < kNumContacts; ++i) {
    auto& c = impl_->chains[i];
    std::vector<std::string> names;
    c.chain = impl_->chainTo(contact_frames[i], &names);
    for (const auto& n : names) {
      const auto it = std::find(joint_names.begin(), joint_names.end(), n);
      if (it == joint_names.end()) {
        throw InputError("URDF: joint '" + n + "' on the chain to '" + contact_frames[i] + "' is not a leg joint");
      }
      c.joint_index.push_back(static_cast<int>(it - joint_names.begin()));
    }
    c.fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(c.chain);
    c.jac = std::make_unique<KDL::ChainJntToJacSolver>(c.chain);
    c.q.resize(c.chain.getNrOfJoints());
    c.J.resize(c.chain.getNrOfJoints());
  }
}

UrdfLegKinematics::~UrdfLegKinematics() = default;

void UrdfLegKinematics::contacts(const LegJointVector& q, const LegJointVector& dq, ContactKinematics& out) const {
  for (int i = 0; i < kNumContacts; ++i) {
    const auto& c = impl_->chains[i];
    const int n = static_cast<int>(c.joint_index.size());
    for (int j = 0; j < n; ++j) c.q(j) = q[c.joint_index[j]];
    KDL::Frame F;
    c.fk->JntToCart(c.q, F);
    c.jac->JntToJac(c.q, c.J);
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int j = 0; j < n; ++j) v += c.J.data.block<3, 1>(0, j) * dq[c.joint_index[j]];
    out.position[i] = Eigen::Vector3d(F.p.x(), F.p.y(), F.p.z());
    out.velocity[i] = v;
  }
}

Pose UrdfLegKinematics::linkInBase(const std::string& link, const LegJointVector& q) const {
  std::vector<std::string> names;
  const KDL::Chain chain = impl_->chainTo(link, &names);
  KDL::JntArray qc(chain.getNrOfJoints());
  for (size_t j = 0; j < names.size(); ++j) {
    const auto it = std::find(impl_->joints.begin(), impl_->joints.end(), names[j]);
    if (it == impl_->joints.end()) throw InputError("URDF: joint '" + names[j] + "' is not a leg joint");
    qc(j) = q[it - impl_->joints.begin()];
  }
  KDL::Frame F;
  KDL::ChainFkSolverPos_recursive(chain).JntToCart(qc, F);
  double x, y, z, w;
  F.M.GetQuaternion(x, y, z, w);
  return Pose(Eigen::Quaterniond(w, x, y, z), Eigen::Vector3d(F.p.x(), F.p.y(), F.p.z()));
}

// ---------------------------------------------------------------------------------------------
// The project's humanoid as URDF.

namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os << std::setprecision(12) << v;
  return os.str();
}

std::string xyz(double x, double y, double z) { return fmt(x) + " " + fmt(y) + " " + fmt(z); }

// A link with its inertial (from humanoidLinks) and an optional box visual.
void link(std::ostringstream& os, const std::string& name, const LinkInertial* in, const std::string& visual_origin = "",
          const std::string& box = "") {
  os << "  <link name=\"" << name << "\">\n";
  if (in) {
    os << "    <inertial>\n      <origin xyz=\"" << xyz(in->com.x(), in->com.y(), in->com.z()) << "\" rpy=\"0 0 0\"/>\n"
       << "      <mass value=\"" << fmt(in->mass) << "\"/>\n"
       << "      <inertia ixx=\"" << fmt(in->inertia.x()) << "\" ixy=\"0\" ixz=\"0\" iyy=\"" << fmt(in->inertia.y())
       << "\" iyz=\"0\" izz=\"" << fmt(in->inertia.z()) << "\"/>\n    </inertial>\n";
  }
  if (!box.empty()) {
    os << "    <visual>\n      <origin xyz=\"" << visual_origin << "\" rpy=\"0 0 0\"/>\n      <geometry><box size=\"" << box
       << "\"/></geometry>\n    </visual>\n";
  }
  os << "  </link>\n";
}

void joint(std::ostringstream& os, const std::string& name, const std::string& type, const std::string& parent,
           const std::string& child, const std::string& origin, const std::string& axis = "",
           const JointLimit* limit = nullptr) {
  os << "  <joint name=\"" << name << "\" type=\"" << type << "\">\n"
     << "    <parent link=\"" << parent << "\"/>\n    <child link=\"" << child << "\"/>\n"
     << "    <origin xyz=\"" << origin << "\" rpy=\"0 0 0\"/>\n";
  if (!axis.empty() && limit) {
    os << "    <axis xyz=\"" << axis << "\"/>\n"
       << "    <limit lower=\"" << fmt(limit->lower) << "\" upper=\"" << fmt(limit->upper) << "\" effort=\""
       << fmt(limit->max_torque) << "\" velocity=\"" << fmt(limit->max_velocity) << "\"/>\n";
  }
  os << "  </joint>\n";
}

}  // namespace

std::string humanoidUrdf(const HumanoidDimensions& d) {
  const std::vector<LinkInertial> links = humanoidLinks(d);
  auto inertial = [&](const std::string& name) -> const LinkInertial* {
    for (const auto& l : links) {
      if (l.name == name) return &l;
    }
    return nullptr;
  };
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n"
        "<!-- polygmap's KUAVO-class humanoid (the simulator's robot), generated by\n"
        "     polygmap::estimation::humanoidUrdf() for the default robot dimensions (config \"robot\").\n"
        "     base_link: pelvis centre, x forward, y left, z up (the IMU frame); torso, head and arms are\n"
        "     rigid on it. Per leg: hip yaw (z), hip roll (x), hip pitch (y) at the hip joint, knee (y) a\n"
        "     thigh below, ankle pitch (y) and roll (x) a shank below the knee; the sole frame is\n"
        "     sole_height below the ankle; the 4 sole corners are the estimator's contact frames. All\n"
        "     joints zero = legs straight down, soles level. Inertials: polygmap::humanoidLinks() (the\n"
        "     MuJoCo physics robot carries the same); limits: config robot.joints. -->\n"
        "<robot name=\"polygmap_humanoid\">\n";
  link(os, "base_link", inertial("pelvis"), "0 0 0", xyz(0.16, d.hip_spacing + 0.1, 0.16));
  const auto& u = d.upper;
  const double torso_h = u.torso_top - 0.08;
  link(os, "torso", inertial("torso"), xyz(0, 0, 0.08 + 0.5 * torso_h), xyz(u.torso_depth, u.torso_width, torso_h));
  joint(os, "torso_joint", "fixed", "base_link", "torso", "0 0 0");
  link(os, "head", inertial("head"));
  joint(os, "head_joint", "fixed", "base_link", "head", "0 0 0");
  for (const char* arm : {"l_arm", "r_arm"}) {
    link(os, arm, inertial(arm));
    joint(os, std::string(arm) + "_joint", "fixed", "base_link", arm, "0 0 0");
  }
  const auto& f = d.foot;
  for (Side s : {Side::Left, Side::Right}) {
    const std::string p = s == Side::Left ? "l_" : "r_";
    const Eigen::Vector3d hip = d.hipInBase(s);
    std::array<JointLimit, 6> lim;
    for (int i = 0; i < 6; ++i) lim[i] = d.joints.forLeg(s, i);
    link(os, p + "hip_yaw_link", inertial(p + "hip_yaw_link"));
    link(os, p + "hip_roll_link", inertial(p + "hip_roll_link"));
    link(os, p + "thigh", inertial(p + "thigh"), xyz(0, 0, -0.5 * d.thigh), xyz(0.08, 0.08, d.thigh));
    link(os, p + "shank", inertial(p + "shank"), xyz(0, 0, -0.5 * d.shank), xyz(0.07, 0.07, d.shank));
    link(os, p + "ankle_pitch_link", inertial(p + "ankle_link"));
    link(os, p + "foot", inertial(p + "foot"), xyz(f.ankle_to_toe - 0.5 * f.length, 0, -0.5 * f.sole_height),
         xyz(f.length, f.width, f.sole_height));
    link(os, p + "sole", nullptr);
    joint(os, p + "hip_yaw", "revolute", "base_link", p + "hip_yaw_link", xyz(hip.x(), hip.y(), hip.z()), "0 0 1", &lim[0]);
    joint(os, p + "hip_roll", "revolute", p + "hip_yaw_link", p + "hip_roll_link", "0 0 0", "1 0 0", &lim[1]);
    joint(os, p + "hip_pitch", "revolute", p + "hip_roll_link", p + "thigh", "0 0 0", "0 1 0", &lim[2]);
    joint(os, p + "knee", "revolute", p + "thigh", p + "shank", xyz(0, 0, -d.thigh), "0 1 0", &lim[3]);
    joint(os, p + "ankle_pitch", "revolute", p + "shank", p + "ankle_pitch_link", xyz(0, 0, -d.shank), "0 1 0", &lim[4]);
    joint(os, p + "ankle_roll", "revolute", p + "ankle_pitch_link", p + "foot", "0 0 0", "1 0 0", &lim[5]);
    joint(os, p + "sole_joint", "fixed", p + "foot", p + "sole", xyz(0, 0, -f.sole_height));
    const char* corner_names[4] = {"toe_left", "toe_right", "heel_left", "heel_right"};
    const auto corners = f.corners();
    for (int c = 0; c < 4; ++c) {
      const std::string cn = p + corner_names[c];
      link(os, cn, nullptr);
      joint(os, cn + "_joint", "fixed", p + "sole", cn, xyz(corners[c].x(), corners[c].y(), corners[c].z()));
    }
  }
  os << "</robot>\n";
  return os.str();
}

}  // namespace polygmap::estimation
