#include "sim/physics/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <mujoco/mujoco.h>

#include "polygmap/core/error.hpp"
#include "polygmap/core/humanoid_links.hpp"
#include "sim/mujoco_world.hpp"

namespace polygmap::sim {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
std::string vec(const Eigen::Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }
std::string vec(double a, double b, double c) { return vec(Eigen::Vector3d(a, b, c)); }
std::string quat(const Eigen::Quaterniond& q) {
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

constexpr const char* kRgba = "0.55 0.57 0.6 1";
// Radius of the sole's contact pads, m.
constexpr double kPadRadius = 0.005;
// Robot geoms collide with the world's (contype 1, conaffinity 1), never with each other.
constexpr const char* kCollide = "contype=\"2\" conaffinity=\"1\"";

const LinkInertial& findLink(const std::vector<LinkInertial>& links, const std::string& name) {
  for (const auto& l : links) {
    if (l.name == name) return l;
  }
  throw InputError("physics robot: no link '" + name + "'");
}

std::string inertial(const LinkInertial& l) {
  if (!(l.mass > 0) || !(l.inertia.minCoeff() > 0)) throw InputError("physics robot: link '" + l.name + "' has no positive mass and inertia");
  return "<inertial pos=\"" + vec(l.com) + "\" mass=\"" + num(l.mass) + "\" diaginertia=\"" + vec(l.inertia) + "\"/>";
}

const JointGroupParams& groupOf(const WalkingControllerParams& c, int i) {
  return i < 3 ? c.hip : (i == 3 ? c.knee : c.ankle);
}

}  // namespace

RobotMjcf physicsRobotMjcf(const HumanoidDimensions& d, const PhysicsParams& p, const RobotMounts& mounts,
                           const RobotStance* stance) {
  if (!mounts.T_base_camera.isFinite() || !mounts.T_base_lidar.isFinite()) throw InputError("physics robot: non-finite sensor mount");
  const std::vector<LinkInertial> links = humanoidLinks(d);
  const FootGeometry& f = d.foot;
  const UpperBodyShape& u = d.upper;
  RobotMjcf out;
  {
    std::ostringstream o;
    o << "  <option timestep=\"" << num(p.timestep) << "\" integrator=\"" << p.integrator << "\" o_solref=\""
      << num(p.contact.timeconst) << " " << num(p.contact.dampratio) << "\" o_solimp=\"" << vec(p.contact.solimp)
      << "\" cone=\"elliptic\" impratio=\"" << num(p.contact.impratio) << "\" noslip_iterations=\"" << p.contact.noslip_iterations
      << "\">\n"
      << "    <flag override=\"enable\"/>\n  </option>\n"
      << "  <size njmax=\"4000\" nconmax=\"800\"/>";
    out.option = o.str();
  }
  std::ostringstream b;
  b << "<body name=\"robot_pelvis\" pos=\"0 0 1\">\n"
    << "  <freejoint name=\"robot_root\"/>\n"
    << "  " << inertial(findLink(links, "pelvis")) << "\n"
    << "  <geom name=\"robot_pelvis_geom\" type=\"box\" size=\"" << vec(0.08, 0.5 * d.hip_spacing + 0.05, 0.08) << "\" rgba=\""
    << kRgba << "\" " << kCollide << "/>\n"
    << "  <site name=\"robot_imu\" pos=\"0 0 0\" size=\"0.01\"/>\n"
    << "  <site name=\"robot_camera\" pos=\"" << vec(mounts.T_base_camera.translation) << "\" quat=\""
    << quat(mounts.T_base_camera.rotation) << "\" size=\"0.01\"/>\n"
    << "  <site name=\"robot_lidar\" pos=\"" << vec(mounts.T_base_lidar.translation) << "\" quat=\""
    << quat(mounts.T_base_lidar.rotation) << "\" size=\"0.01\"/>\n";
  // The upper body: rigid children of the pelvis (no joint = welded).
  const double torso_h = u.torso_top - 0.08;
  b << "  <body name=\"robot_torso\">\n"
    << "    " << inertial(findLink(links, "torso")) << "\n"
    << "    <geom name=\"robot_torso_geom\" type=\"box\" pos=\"" << vec(0, 0, 0.08 + 0.5 * torso_h) << "\" size=\""
    << vec(0.5 * u.torso_depth, 0.5 * u.torso_width, 0.5 * torso_h) << "\" rgba=\"" << kRgba << "\" " << kCollide << "/>\n"
    << "  </body>\n"
    << "  <body name=\"robot_head\">\n"
    << "    " << inertial(findLink(links, "head")) << "\n"
    << "    <geom name=\"robot_head_geom\" type=\"sphere\" pos=\"" << vec(0, 0, u.torso_top + u.neck + u.head_radius) << "\" size=\""
    << num(u.head_radius) << "\" rgba=\"" << kRgba << "\" " << kCollide << "/>\n"
    << "  </body>\n";
  for (double s : {1.0, -1.0}) {
    const std::string n = s > 0 ? "l_arm" : "r_arm";
    const double z0 = u.torso_top - 0.05, y = s * 0.5 * u.shoulder_width;
    b << "  <body name=\"robot_" << n << "\">\n"
      << "    " << inertial(findLink(links, n)) << "\n"
      << "    <geom name=\"robot_" << n << "_geom\" type=\"capsule\" fromto=\"" << vec(0, y, z0) << " " << vec(0, y, z0 - u.arm_length)
      << "\" size=\"" << num(u.arm_radius) << "\" rgba=\"" << kRgba << "\" " << kCollide << "/>\n"
      << "  </body>\n";
  }
  const auto& ctrl = p.controller;
  for (Side side : {Side::Left, Side::Right}) {
    const std::string s = side == Side::Left ? "l_" : "r_";
    const std::string r = "robot_" + s;
    auto joint = [&](int i, const char* axis) {
      const JointLimit lim = d.joints.forLeg(side, i);
      const JointGroupParams& g = groupOf(ctrl, i);
      return "<joint name=\"" + std::string(kLegJointNames[6 * static_cast<int>(side) + i]) + "\" type=\"hinge\" axis=\"" + axis +
             "\" limited=\"true\" range=\"" + num(lim.lower) + " " + num(lim.upper) + "\" armature=\"" + num(g.armature) +
             "\" damping=\"" + num(g.damping) + "\"/>";
    };
    const Eigen::Vector3d hip = d.hipInBase(side);
    // Collision capsules end one radius short of the ankle: the visual envelope's rounded end
    // reaches below the ankle, close to the sole, where a real shank has the ankle's motors.
    const double rt = d.body.thigh_radius, rs = d.body.shank_radius;
    b << "  <body name=\"" << r << "hip_yaw\" pos=\"" << vec(hip) << "\">\n"
      << "    " << joint(0, "0 0 1") << "\n    " << inertial(findLink(links, s + "hip_yaw_link")) << "\n"
      << "    <body name=\"" << r << "hip_roll\">\n"
      << "      " << joint(1, "1 0 0") << "\n      " << inertial(findLink(links, s + "hip_roll_link")) << "\n"
      << "      <body name=\"" << r << "thigh\">\n"
      << "        " << joint(2, "0 1 0") << "\n        " << inertial(findLink(links, s + "thigh")) << "\n"
      << "        <geom name=\"" << r << "thigh_geom\" type=\"capsule\" fromto=\"0 0 0 " << vec(0, 0, -d.thigh) << "\" size=\""
      << num(rt) << "\" rgba=\"" << kRgba << "\" " << kCollide << "/>\n"
      << "        <body name=\"" << r << "shank\" pos=\"" << vec(0, 0, -d.thigh) << "\">\n"
      << "          " << joint(3, "0 1 0") << "\n          " << inertial(findLink(links, s + "shank")) << "\n"
      << "          <geom name=\"" << r << "shank_geom\" type=\"capsule\" fromto=\"0 0 0 " << vec(0, 0, -d.shank) << "\" size=\""
      << num(rs) << "\" rgba=\"" << kRgba << "\" contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n"
      << "          <geom name=\"" << r << "shank_collision\" type=\"capsule\" fromto=\"0 0 0 "
      << vec(0, 0, -std::max(0.0, d.shank - rs - f.sole_height)) << "\" size=\"" << num(rs) << "\" " << kCollide
      << " group=\"3\"/>\n"
      << "          <body name=\"" << r << "ankle\" pos=\"" << vec(0, 0, -d.shank) << "\">\n"
      << "            " << joint(4, "0 1 0") << "\n            " << inertial(findLink(links, s + "ankle_link")) << "\n"
      << "            <body name=\"" << r << "foot\">\n"
      << "              " << joint(5, "1 0 0") << "\n              " << inertial(findLink(links, s + "foot")) << "\n";
    const double top = std::max(d.body.foot_top, 0.01);
    // The foot box's bottom is the sole; under it ten small spheres (pads, two rows of five
    // along the sole, their bottoms on the sole) add contacts: a box meets a box (a straight
    // tread) at several points, but a convex mesh (a spiral's wedge) at one, which neither holds
    // a moment nor a twist (stance feet slipped 4 mm and 1 deg per step on the spiral).
    b << "              <geom name=\"" << r << "foot_geom\" type=\"box\" pos=\""
      << vec(f.ankle_to_toe - 0.5 * f.length, 0, -f.sole_height + 0.5 * top) << "\" size=\"" << vec(0.5 * f.length, 0.5 * f.width, 0.5 * top)
      << "\" friction=\"" << num(p.contact.friction) << " 0.005 0.0001\" rgba=\"" << kRgba << "\" " << kCollide << "/>\n";
    for (int ix = 0; ix < 5; ++ix) {
      for (int iy = 0; iy < 2; ++iy) {
        const double x = -f.ankleToHeel() + kPadRadius + ix * 0.25 * (f.length - 2 * kPadRadius);
        const double y = (iy == 0 ? 1.0 : -1.0) * (0.5 * f.width - kPadRadius);
        b << "              <geom name=\"" << r << "foot_pad_" << ix << iy << "\" type=\"sphere\" size=\"" << num(kPadRadius)
          << "\" pos=\"" << vec(x, y, -f.sole_height + kPadRadius) << "\" friction=\"" << num(p.contact.friction)
          << " 0.005 0.0001\" " << kCollide << " group=\"3\"/>\n";
      }
    }
    b << ""
      << "              <site name=\"" << r << "sole\" pos=\"" << vec(0, 0, -f.sole_height) << "\" size=\"0.005\"/>\n";
    // Touch zones: the sole's quadrants, 5 mm wider on their outer sides (the contact points of
    // a box on a box lie on its edges), 1 cm above and below the sole.
    const double xm = 0.5 * (f.ankle_to_toe - f.ankleToHeel()), hx = 0.25 * f.length + 0.0025, hy = 0.25 * f.width + 0.0025;
    const char* corner_names[4] = {"toe_left", "toe_right", "heel_left", "heel_right"};
    for (int c = 0; c < 4; ++c) {
      const double sx = c < 2 ? 1.0 : -1.0, sy = (c % 2 == 0) ? 1.0 : -1.0;
      const Eigen::Vector3d centre(xm + sx * hx, sy * hy, -f.sole_height);  // inner sides on the sole's centre lines
      b << "              <site name=\"" << r << corner_names[c] << "\" type=\"box\" pos=\"" << vec(centre) << "\" size=\""
        << vec(hx, hy, 0.01) << "\" rgba=\"0 0 0 0\"/>\n";
    }
    b << "            </body>\n          </body>\n        </body>\n      </body>\n    </body>\n  </body>\n";
  }
  b << "</body>";
  out.body = b.str();

  std::ostringstream x;
  x << "  <actuator>\n";
  for (int i = 0; i < kNumLegJoints; ++i) {
    const JointLimit lim = d.joints.forLeg(i < 6 ? Side::Left : Side::Right, i % 6);
    x << "    <motor name=\"robot_motor_" << kLegJointNames[i] << "\" joint=\"" << kLegJointNames[i]
      << "\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\"" << num(-lim.max_torque) << " " << num(lim.max_torque) << "\"/>\n";
  }
  x << "  </actuator>\n  <sensor>\n"
    << "    <accelerometer name=\"robot_accelerometer\" site=\"robot_imu\"/>\n"
    << "    <gyro name=\"robot_gyro\" site=\"robot_imu\"/>\n";
  for (const char* s : {"l_", "r_"}) {
    for (const char* c : {"toe_left", "toe_right", "heel_left", "heel_right"}) {
      x << "    <touch name=\"robot_" << s << c << "_touch\" site=\"robot_" << s << c << "\"/>\n";
    }
  }
  x << "  </sensor>";
  if (stance) {
    if (!stance->T_world_base.isFinite() || !stance->q.allFinite()) throw InputError("physics robot: non-finite stance");
    const Pose& T = stance->T_world_base;
    // qpos: the free joint (position, quaternion w x y z), then the legs' joints in tree order.
    x << "\n  <keyframe>\n    <key name=\"stance\" qpos=\"" << vec(T.translation) << " " << quat(T.rotation);
    for (int i = 0; i < kNumLegJoints; ++i) x << " " << num(stance->q[i]);
    x << "\"/>\n  </keyframe>";
  }
  out.sections = x.str();
  return out;
}

void addPhysicsRobot(MjcfOptions& options, const HumanoidDimensions& dims, const PhysicsParams& params, const RobotMounts& mounts,
                     const RobotStance* stance) {
  const RobotMjcf m = physicsRobotMjcf(dims, params, mounts, stance);
  options.robot_bodies = m.body;
  options.option = m.option;
  options.sections = m.sections;
}

// --- PhysicsRobot ------------------------------------------------------------------------------

namespace {

int need(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw InputError("physics robot: the model has no '" + name + "'");
  return id;
}

Pose sitePose(const mjData* d, int site) {
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = d->site_xmat[9 * site + 3 * r + c];
  }
  return Pose(R, Eigen::Vector3d(d->site_xpos[3 * site], d->site_xpos[3 * site + 1], d->site_xpos[3 * site + 2]));
}

}  // namespace

PhysicsRobot::PhysicsRobot(MujocoWorld& world, const HumanoidDimensions&) : world_(world) {
  const mjModel* m = world.model();
  base_body_ = need(m, mjOBJ_BODY, "robot_pelvis");
  const int root = need(m, mjOBJ_JOINT, "robot_root");
  base_qpos_ = m->jnt_qposadr[root];
  base_dof_ = m->jnt_dofadr[root];
  for (int i = 0; i < kNumLegJoints; ++i) {
    const int j = need(m, mjOBJ_JOINT, kLegJointNames[i]);
    qpos_[i] = m->jnt_qposadr[j];
    dof_[i] = m->jnt_dofadr[j];
    actuator_[i] = need(m, mjOBJ_ACTUATOR, std::string("robot_motor_") + kLegJointNames[i]);
  }
  const char* corner_names[4] = {"toe_left", "toe_right", "heel_left", "heel_right"};
  for (Side s : {Side::Left, Side::Right}) {
    const std::string p = std::string("robot_") + (s == Side::Left ? "l_" : "r_");
    const int i = static_cast<int>(s);
    for (int c = 0; c < 4; ++c) {
      touch_adr_[4 * i + c] = m->sensor_adr[need(m, mjOBJ_SENSOR, p + corner_names[c] + "_touch")];
    }
    sole_site_[i] = need(m, mjOBJ_SITE, p + "sole");
    foot_body_[i] = need(m, mjOBJ_BODY, p + "foot");
    foot_geom_[i] = need(m, mjOBJ_GEOM, p + "foot_geom");
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] == foot_body_[i]) foot_geoms_[i].push_back(g);
    }
  }
  accel_adr_ = m->sensor_adr[need(m, mjOBJ_SENSOR, "robot_accelerometer")];
  gyro_adr_ = m->sensor_adr[need(m, mjOBJ_SENSOR, "robot_gyro")];
  imu_site_ = need(m, mjOBJ_SITE, "robot_imu");
  camera_site_ = need(m, mjOBJ_SITE, "robot_camera");
  // The robot's bodies form one subtree: its root and every later body whose root is it.
  first_body_ = last_body_ = base_body_;
  for (int bb = base_body_ + 1; bb < m->nbody && m->body_rootid[bb] == base_body_; ++bb) last_body_ = bb;
}

void PhysicsRobot::setPosition(const Pose& T, const LegJointVector& q) {
  double* qp = world_.data()->qpos + base_qpos_;
  qp[0] = T.translation.x();
  qp[1] = T.translation.y();
  qp[2] = T.translation.z();
  qp[3] = T.rotation.w();
  qp[4] = T.rotation.x();
  qp[5] = T.rotation.y();
  qp[6] = T.rotation.z();
  for (int i = 0; i < kNumLegJoints; ++i) world_.data()->qpos[qpos_[i]] = q[i];
}

void PhysicsRobot::setState(const Pose& T, const LegJointVector& q) {
  if (!T.isFinite() || !q.allFinite()) throw InputError("physics robot: non-finite state");
  mjModel* m = world_.model();
  mjData* d = world_.data();
  setPosition(T, q);
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = 0.0;
  mj_forward(m, d);
}

Pose PhysicsRobot::basePose() const {
  const double* qp = world_.data()->qpos + base_qpos_;
  return Pose(Eigen::Quaterniond(qp[3], qp[4], qp[5], qp[6]), Eigen::Vector3d(qp[0], qp[1], qp[2]));
}

Eigen::Vector3d PhysicsRobot::baseVelocity() const {
  const double* v = world_.data()->qvel + base_dof_;
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d PhysicsRobot::baseAngularVelocity() const {
  const double* v = world_.data()->qvel + base_dof_;  // a free joint's angular velocity is in the body frame
  return {v[3], v[4], v[5]};
}

LegJointVector PhysicsRobot::q() const {
  LegJointVector q;
  for (int i = 0; i < kNumLegJoints; ++i) q[i] = world_.data()->qpos[qpos_[i]];
  return q;
}

LegJointVector PhysicsRobot::dq() const {
  LegJointVector v;
  for (int i = 0; i < kNumLegJoints; ++i) v[i] = world_.data()->qvel[dof_[i]];
  return v;
}

Pose PhysicsRobot::solePose(Side side) const { return sitePose(world_.data(), sole_site_[static_cast<int>(side)]); }

Pose PhysicsRobot::cameraPose() const { return sitePose(world_.data(), camera_site_); }

Eigen::Vector3d PhysicsRobot::accelerometer() const {
  const double* s = world_.data()->sensordata + accel_adr_;
  return {s[0], s[1], s[2]};
}

Eigen::Vector3d PhysicsRobot::gyro() const {
  const double* s = world_.data()->sensordata + gyro_adr_;
  return {s[0], s[1], s[2]};
}

std::array<double, kNumContacts> PhysicsRobot::cornerForces() const {
  std::array<double, kNumContacts> f{};
  for (int i = 0; i < kNumContacts; ++i) f[i] = world_.data()->sensordata[touch_adr_[i]];
  return f;
}

double PhysicsRobot::footForce(Side side) const {
  const auto f = cornerForces();
  const int o = 4 * static_cast<int>(side);
  return f[o] + f[o + 1] + f[o + 2] + f[o + 3];
}

std::optional<Eigen::Vector2d> PhysicsRobot::centreOfPressure(double* total_force) const {
  const mjModel* m = world_.model();
  const mjData* d = world_.data();
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  double fz = 0.0;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const bool foot1 = isFootGeom(c.geom1, Side::Left) || isFootGeom(c.geom1, Side::Right);
    const bool foot2 = isFootGeom(c.geom2, Side::Left) || isFootGeom(c.geom2, Side::Right);
    if (foot1 == foot2) continue;  // neither (or both: robot geoms never collide with each other)
    mjtNum f[6];
    mj_contactForce(m, d, i, f);
    // The force in the contact frame (rows of c.frame: normal, then the two tangents) to world;
    // its vertical part on the sole is positive whichever geom the sole is.
    double z = 0.0;
    for (int k = 0; k < 3; ++k) z += f[k] * c.frame[3 * k + 2];
    z = std::abs(z);
    moment += z * Eigen::Vector2d(c.pos[0], c.pos[1]);
    fz += z;
  }
  if (total_force) *total_force = fz;
  if (fz < 1.0) return std::nullopt;
  return Eigen::Vector2d(moment / fz);
}

void PhysicsRobot::setTorques(const LegJointVector& tau) {
  for (int i = 0; i < kNumLegJoints; ++i) world_.data()->ctrl[actuator_[i]] = tau[i];
}

Eigen::Vector3d PhysicsRobot::centreOfMass() const {
  const double* c = world_.data()->subtree_com + 3 * base_body_;
  return {c[0], c[1], c[2]};
}

bool PhysicsRobot::isFootGeom(int g, Side side) const {
  const auto& v = foot_geoms_[static_cast<int>(side)];
  return std::find(v.begin(), v.end(), g) != v.end();
}

bool PhysicsRobot::isRobotGeom(int g) const {
  const int body = world_.model()->geom_bodyid[g];
  return body >= first_body_ && body <= last_body_;
}

}  // namespace polygmap::sim
