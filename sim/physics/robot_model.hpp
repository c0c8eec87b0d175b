#pragma once
/// @file The physical humanoid in MuJoCo: its MJCF, generated from `HumanoidDimensions` (the
/// same dimensions, link inertials (`humanoidLinks`) and joint limits as the analytic
/// kinematics and the shipped URDF), and `PhysicsRobot`, the robot's handles in a loaded model.
///
/// The model: a free-floating pelvis (`robot_pelvis`, the base frame: x forward, y left, z up)
/// with torso, head and arms rigid on it; per leg 6 hinge joints named `kLegJointNames`, in the
/// chain of `HumanoidKinematics` (hip yaw z, roll x, pitch y at the hip point; knee y a thigh
/// below; ankle pitch y and roll x a shank below the knee), each with its range
/// (`robot.joints`), rotor armature and viscous damping (`physics.controller.<group>`), driven
/// by a torque motor limited to the joint's max_torque. The feet are boxes over the sole
/// rectangle (26 x 9.6 cm by default) from the sole up to `body.foot_top`; thighs and shanks are
/// the capsules of `BodyEnvelope` (what the camera's self-filter expects to see); under each sole
/// ten small spheres (pads, two rows of five along its long edges) add contact points.
/// Robot geoms collide with the world, never with each other.
///
/// Sites: `robot_imu` (base origin, base axes: the IMU), `robot_camera` (the depth camera's
/// optical frame, x right, y down, z forward), `robot_lidar` (the LiDAR mount), `robot_<s>_sole`
/// (the sole frame of `FootGeometry`), and per foot 4 touch-sensor zones, one per sole quadrant
/// in `Corner` order (toe-left, toe-right, heel-left, heel-right): the load on each quadrant is
/// the estimator's load on that corner. Sensors: accelerometer and gyro at `robot_imu`, a touch
/// sensor per quadrant (8).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "polygmap/core/foot.hpp"
#include "polygmap/core/humanoid.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/core/sensor_data.hpp"
#include "sim/physics/physics_params.hpp"
#include "sim/scene.hpp"

namespace polygmap::sim {

class MujocoWorld;

/// Where the robot's sensors sit on the base (base_link frame).
struct RobotMounts {
  Pose T_base_camera;  ///< depth camera optical frame
  Pose T_base_lidar;   ///< LiDAR frame
};

/// A standing configuration: base pose (world) and the 12 joint angles.
struct RobotStance {
  Pose T_world_base;
  LegJointVector q = LegJointVector::Zero();
};

/// MJCF fragments of the robot, to merge into a scene's document (see `addPhysicsRobot`).
struct RobotMjcf {
  std::string option;    ///< the <option> element (timestep, integrator, contact override)
  std::string body;      ///< the robot's <body> tree (for <worldbody>)
  std::string sections;  ///< <actuator> and <sensor> (after <worldbody>)
};

/// The robot's MJCF from its dimensions and the physics parameters.
/// @throws InputError when the dimensions or parameters give a model MuJoCo could not simulate
/// (e.g. a non-positive mass).
/// With `stance`, the document carries it as the keyframe "stance" (MuJoCo's viewer and
/// mj_resetDataKeyframe start the robot standing there).
RobotMjcf physicsRobotMjcf(const HumanoidDimensions& dims, const PhysicsParams& params, const RobotMounts& mounts,
                           const RobotStance* stance = nullptr);

/// Puts the robot into `options` (options.robot_bodies, .option, .sections) for toMjcf().
void addPhysicsRobot(MjcfOptions& options, const HumanoidDimensions& dims, const PhysicsParams& params,
                     const RobotMounts& mounts, const RobotStance* stance = nullptr);

/// The robot's handles (ids and addresses) in a loaded model, and its state read and written in
/// polygmap's types. All poses are in MuJoCo's world frame (polygmap's `world`).
class PhysicsRobot {
 public:
  /// Binds to the robot in `world` (a model built with addPhysicsRobot()).
  /// @throws InputError when an element of the robot is missing from the model.
  PhysicsRobot(MujocoWorld& world, const HumanoidDimensions& dims);

  /// Sets the base pose and the joint angles (velocities zero) and runs mj_forward.
  void setState(const Pose& T_world_base, const LegJointVector& q);
  /// Writes the base pose and the joint angles into qpos only (no velocities, no mj_forward).
  void setPosition(const Pose& T_world_base, const LegJointVector& q);

  Pose basePose() const;                      ///< ᵂT_base
  Eigen::Vector3d baseVelocity() const;       ///< base origin velocity, world, m/s
  Eigen::Vector3d baseAngularVelocity() const;///< base angular velocity, base frame, rad/s
  LegJointVector q() const;                   ///< joint angles, `kLegJointNames` order, rad
  LegJointVector dq() const;                  ///< joint rates, rad/s
  Pose solePose(Side side) const;             ///< ᵂT_sole
  Pose cameraPose() const;                    ///< ᵂT_camera (optical frame)
  /// Specific force (m/s^2) and angular rate (rad/s) at the IMU, base frame: MuJoCo's
  /// accelerometer and gyro sensors (noise-free).
  Eigen::Vector3d accelerometer() const;
  Eigen::Vector3d gyro() const;
  /// Normal force on each sole quadrant, `contactIndex(side, corner)` order, N.
  std::array<double, kNumContacts> cornerForces() const;
  /// Total normal force on a sole, N.
  double footForce(Side side) const;
  /// The centre of pressure of every sole contact (world xy: the vertical contact forces'
  /// weighted mean position, from MuJoCo's contact list) and their total vertical force (N);
  /// nullopt when no sole carries 1 N. The truth, for the judge and the plots.
  std::optional<Eigen::Vector2d> centreOfPressure(double* total_force = nullptr) const;
  /// Writes the 12 joint torques (N m) to the motors (clamped by MuJoCo to their ranges).
  void setTorques(const LegJointVector& tau);
  /// The robot's centre of mass, world (as of the last mj_forward / mj_step).
  Eigen::Vector3d centreOfMass() const;

  // Indices for code that works on MuJoCo's arrays directly (the controller, the judge).
  int baseBody() const { return base_body_; }
  int baseQposAdr() const { return base_qpos_; }
  int baseDofAdr() const { return base_dof_; }
  int jointQposAdr(int i) const { return qpos_[i]; }
  int jointDofAdr(int i) const { return dof_[i]; }
  int footBody(Side s) const { return foot_body_[static_cast<int>(s)]; }
  int footGeom(Side s) const { return foot_geom_[static_cast<int>(s)]; }
  int soleSite(Side s) const { return sole_site_[static_cast<int>(s)]; }
  /// True when geom `g` belongs to the robot.
  bool isRobotGeom(int g) const;
  /// True when geom `g` is one of the foot's (its box or a sole pad).
  bool isFootGeom(int g, Side side) const;

  MujocoWorld& world() { return world_; }
  const MujocoWorld& world() const { return world_; }

 private:
  MujocoWorld& world_;
  int base_body_ = -1, base_qpos_ = -1, base_dof_ = -1;
  std::array<int, kNumLegJoints> qpos_{}, dof_{}, actuator_{};
  std::array<int, kNumContacts> touch_adr_{};
  int accel_adr_ = -1, gyro_adr_ = -1;
  int imu_site_ = -1, camera_site_ = -1;
  std::array<int, 2> sole_site_{}, foot_body_{}, foot_geom_{};
  std::array<std::vector<int>, 2> foot_geoms_;
  int first_body_ = 0, last_body_ = 0;  ///< the robot's bodies are [first_body_, last_body_]
};

}  // namespace polygmap::sim
