#pragma once
/// @file The physical robot's walking controller: it takes the footstep message a KUAVO
/// controller takes (`KuavoTargets`) and walks it with joint torques,
/// seeing only what a real controller sees: its encoders, its IMU and its foot force sensors.
///
/// Per tick (physics.controller.rate_hz):
///  1. State estimate in the controller's frame (leg odometry): a loaded foot stays where it
///     landed (its anchor, level); the base orientation is the gyro integrated and pulled
///     towards what the loaded soles' kinematics say (attitude_gain), the base position the
///     anchors minus the legs' forward kinematics, the CoM from the model's mass distribution
///     (the controller's own MuJoCo model of the robot, `humanoidLinks`).
///  2. Centre of mass: ZMP preview control (Kajita 2003, `ZmpPreview`) on the schedule's ZMP
///     reference (`StepSchedule`), with a divergent-component (DCM) stabiliser that moves the
///     CoM reference by dcm_gain times the measured DCM error ξ − ξ_ref, ξ = c + ċ/ω.
///  3. Whole-body targets: the pelvis placed so that the model's CoM is on the reference, at
///     the plan's torso height and yaw, upright; stance legs by inverse kinematics from that
///     pelvis to their anchors (the stance legs hold the torso upright); the swing leg by inverse
///     kinematics from the *measured* pelvis to the swing reference (the foot goes where the plan
///     says in the world whatever the torso does); the swing sole itself is a task: the
///     reference's acceleration plus PD on its pose (swing_kp, swing_kd).
///  4. Torques: inverse dynamics of the controller's model (M(q) q̈ + h(q, q̇) = Sᵀτ + J_cᵀλ):
///     the stance feet's wrenches λ solve the floating base's 6 rows for the reference CoM
///     acceleration (in double support the least-norm split about the ZMP reference's share,
///     each foot's CoP kept on its sole), τ_ff the joint rows; plus PD on the IK targets;
///     clamped to each joint's max_torque.
///  5. Touchdown by force (`ContactDetector`): a swing foot that is loaded after
///     early_contact_phase of its swing, with its sole within touchdown_height_gate of the target's
///     height, has landed (an early landing stops the swing there); one loaded higher up is held
///     on something on its way (a heel on the nosing it leaves): its reference stops descending
///     there and moves on across, and the controller gives up if it is still held at the planned
///     touchdown ("held up"); one that is not loaded at the planned touchdown keeps descending at
///     search_speed, the plan's clock held, for at most search_depth, then the controller gives
///     up ("no support").
///
/// From rest (no plan running) a new plan's first lift-off waits weight_shift_time while the
/// ZMP moves to the first stance foot. A plan that arrives while one is running replaces it
/// (SS replanning) on a continuous CoM reference.
///
/// Frames: the controller's frame is its leg odometry's, started at the base pose it is given;
/// a plan comes in its own frame (the pipeline's odometry) with the base pose in that frame at
/// the plan's stamp, and is mapped into the controller's frame by the yaw and translation that
/// make the two base poses agree.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "polygmap/core/humanoid.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/core/sensor_data.hpp"
#include "io/kuavo_targets.hpp"
#include "sim/physics/physics_params.hpp"
#include "sim/physics/robot_model.hpp"
#include "sim/physics/step_schedule.hpp"
#include "sim/physics/touchdown.hpp"
#include "sim/physics/zmp_preview.hpp"

namespace polygmap::sim {

/// What the controller's sensors give it at one tick.
struct ControllerSensors {
  Timestamp t = 0.0;
  LegJointVector q = LegJointVector::Zero();   ///< encoder angles, rad
  LegJointVector dq = LegJointVector::Zero();  ///< encoder rates, rad/s
  ImuSample imu;                               ///< the latest IMU sample (base frame)
  std::array<double, 2> foot_force{0.0, 0.0};  ///< normal force per sole [left, right], N
};

/// A touchdown as the controller saw it.
struct TouchdownEvent {
  int swing = 0;           ///< index of the swing in its plan
  int plan = 0;            ///< which plan (setPlan calls, from 0)
  Side side = Side::Left;
  Timestamp t = 0.0;       ///< when the force detector said "loaded", s
  double delay = 0.0;      ///< plan-clock time held waiting for the contact (late touchdown), s
  bool early = false;      ///< loaded before the planned touchdown
};

/// The controller's state as a status (for the loop and the report).
enum class ControllerStatus { Standing, Walking, Failed };

class WalkingController {
 public:
  /// `T_base0` and `q0`: the robot's pose (the controller frame's origin) and joint angles at
  /// the start, both feet loaded. `robot_model_xml`: an MJCF of the robot alone (its own model).
  /// @throws InputError for invalid parameters or a model without the robot.
  WalkingController(const HumanoidDimensions& dims, const PhysicsParams& params, const std::string& robot_model_xml,
                    const Pose& T_base0, const LegJointVector& q0);
  ~WalkingController();
  WalkingController(const WalkingController&) = delete;
  WalkingController& operator=(const WalkingController&) = delete;

  /// A new footstep message, in the frame where the robot's base was `T_plan_base` at the
  /// message's time 0 (`now`: the controller's clock then).
  /// @throws InputError for an inconsistent message.
  void setPlan(const KuavoTargets& msg, const Pose& T_plan_base, Timestamp now);

  /// Ends the current plan at `now`: the feet stay where they are (a swing in progress first
  /// lands on its target) and the ZMP moves to the middle of the feet.
  void stop(Timestamp now);

  /// One tick: the joint torques (N m, `kLegJointNames` order), within the joints' limits.
  LegJointVector update(const ControllerSensors& in);

  ControllerStatus status() const { return status_; }
  const std::string& failure() const { return failure_; }
  /// True while a plan's swings or weight transfers are still to come.
  bool walking() const { return status_ == ControllerStatus::Walking; }
  /// Swings of the current plan whose weight transfer is complete.
  int swingsDone() const { return swings_done_; }
  /// Every touchdown so far, in order.
  const std::vector<TouchdownEvent>& touchdowns() const { return touchdowns_; }
  /// Foot loaded, as the controller's force detector says.
  bool loaded(Side s) const { return detectors_[static_cast<int>(s)].loaded(); }

  // The controller's own view (controller frame), for the report and tests.
  Pose baseEstimate() const { return T_base_; }
  Eigen::Vector3d comEstimate() const { return com_; }
  Eigen::Vector2d zmpReference() const { return zmp_ref_; }
  Eigen::Vector3d comReference() const;
  Eigen::Vector3d comReferenceVelocity() const;
  Eigen::Vector3d comReferenceAcceleration() const;
  /// The contact wrenches' centre of pressure the feed-forward asked for (controller frame).
  Eigen::Vector2d zmpCommanded() const { return zmp_cmd_; }
  const LegJointVector& jointTargets() const { return q_ref_; }
  /// The swing foot's reference pose (controller frame) while a swing is in progress.
  const Pose& swingReferencePose() const { return swing_ref_; }
  bool swinging() const { return swinging_; }
  const LegJointVector& feedForward() const { return tau_ff_; }
  /// The last tick's torques before the clamp to the joints' limits, N m.
  const LegJointVector& demand() const { return demand_; }
  /// Controller frame <- the current plan's frame.
  const Pose& planToController() const { return T_ctrl_plan_; }

 private:
  struct Model;
  void estimate(const ControllerSensors& in);
  void advancePlan(const ControllerSensors& in);
  void stepPreview();
  void endPreviewPeriod();
  Pose swingReference(double tau);
  void computeTargets();
  LegJointVector torques(const ControllerSensors& in);
  void fail(const std::string& why);

  HumanoidDimensions dims_;
  PhysicsParams p_;
  HumanoidKinematics kin_;
  std::unique_ptr<Model> model_;
  Eigen::Matrix3d R_att_ = Eigen::Matrix3d::Identity();  ///< attitude estimate ᵂR_base
  std::array<ContactDetector, 2> detectors_;
  ZmpPreview preview_;
  PreviewAxis ax_, ay_;
  double preview_u_x_ = 0.0, preview_u_y_ = 0.0;  ///< jerk of the current preview period
  double preview_phase_ = 0.0;                    ///< time since the last preview step, s
  double omega_ = 3.5;                            ///< LIPM natural frequency sqrt(g / z_c), 1/s

  ControllerStatus status_ = ControllerStatus::Standing;
  std::string failure_;
  Timestamp t_ = 0.0, t_last_imu_ = -1.0;
  bool started_ = false;

  // Feet: loaded feet are anchored where they landed (controller frame, yaw-only rotation).
  std::array<Pose, 2> anchor_;
  std::array<bool, 2> stance_{true, true};
  // The plan.
  std::optional<StepSchedule> schedule_;
  Pose T_ctrl_plan_;
  int plan_count_ = 0;
  double tau_ = 0.0;         ///< plan clock, s
  double held_ = 0.0;        ///< plan-clock time held in the current swing's search, s
  int swing_ = 0;            ///< index of the next / current swing
  int swings_done_ = 0;
  bool swinging_ = false;
  Pose swing_start_;         ///< the swing foot's pose at lift-off
  Pose swing_ref_;           ///< its reference now
  Eigen::Vector4d swing_v_ref_ = Eigen::Vector4d::Zero(), swing_a_ref_ = Eigen::Vector4d::Zero();  ///< [xyz, yaw] rates of the reference
  double search_ = 0.0;      ///< how far below the target the search has gone, m
  std::optional<double> blocked_z_;  ///< the swing sole's height while it is loaded above the touchdown gate
  std::vector<TouchdownEvent> touchdowns_;

  // Estimates and references.
  Pose T_base_;              ///< estimated base pose
  Eigen::Vector3d v_base_ = Eigen::Vector3d::Zero(), omega_base_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_ = Eigen::Vector3d::Zero(), com_vel_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_offset_ = Eigen::Vector3d::Zero();  ///< model CoM − pelvis at the reference posture (world axes)
  Eigen::Vector2d zmp_ref_ = Eigen::Vector2d::Zero(), zmp_cmd_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d zmp_des_ = Eigen::Vector2d::Zero();  ///< the ZMP the desired accelerations needed (before projection)
  Eigen::Vector3d torso_ref_ = Eigen::Vector3d::Zero();
  double yaw_ref_ = 0.0;
  Pose T_base_ref_;
  Eigen::Vector3d v_base_ref_ = Eigen::Vector3d::Zero(), a_base_ref_ = Eigen::Vector3d::Zero();
  LegJointVector q_ref_ = LegJointVector::Zero(), dq_ref_ = LegJointVector::Zero(), tau_ff_ = LegJointVector::Zero();
  LegJointVector demand_ = LegJointVector::Zero();
  bool have_ref_ = false;
};

/// An MJCF document of the robot alone (no scene): the controller's model of itself.
std::string robotOnlyMjcf(const HumanoidDimensions& dims, const PhysicsParams& params, const RobotMounts& mounts);

}  // namespace polygmap::sim
