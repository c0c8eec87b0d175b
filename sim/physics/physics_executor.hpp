#pragma once
/// @file The physical robot as the closed loop's executor: MuJoCo integrates the humanoid
/// (sim/physics/robot_model.hpp) under gravity, contacts and the walking controller's torques
/// (sim/physics/walking_controller.hpp); its sensors are read from the physics through the noise
/// models; the judge alone reads the truth.
///
/// Per physics step (physics.timestep): the controller's sensors (encoders through the encoder
/// model's backlash, calibration and noise; the latest IMU sample; the soles' normal forces),
/// one controller tick (physics.controller.rate_hz must divide the physics rate), the torques
/// to the motors, mj_step. The IMU is sampled at sim.imu.rate_hz from MuJoCo's accelerometer and
/// gyro; the contact stream is the soles' force detector (physics.contact_detection: threshold,
/// hysteresis, the sensor's delay). A sensor reading the loop asks for at time t is the one the
/// robot took at the last physics step at or before t.
///
/// Judging: a step's landing is the true sole pose when the controller's force detector says the
/// foot is loaded, against the plan's target mapped by the plan's correction (the same e_m as the
/// kinematic robot's); its support and tread from the true solids; every control tick, contacts
/// between the robot and anything but the top of a tread (a toe on a riser, a heel on a nosing's
/// face, a shank on an edge) are counted, and one deeper than loop.collision_tolerance fails the
/// step; a fall (physics.fall) ends the run.

#include <array>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "io/kuavo_targets.hpp"
#include "sim/judge.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/physics/robot_model.hpp"
#include "sim/physics/touchdown.hpp"
#include "sim/physics/walking_controller.hpp"
#include "sim/robot_executor.hpp"
#include "sim/sensor_models.hpp"

namespace polygmap::sim {

/// What the physics saw over a run (for run.json and the report).
struct PhysicsStats {
  double max_torque_ratio = 0.0;  ///< largest applied |tau| / max_torque over every joint and tick (<= 1: clamped)
  double max_demand_ratio = 0.0;  ///< ... of the controller's torques before the clamp (> 1: a joint saturated)
  std::string max_torque_joint;   ///< the joint it happened at
  double max_penetration = 0.0;   ///< deepest contact penetration of a sole into a tread, m
  int edge_contact_ticks = 0;     ///< control ticks with a contact other than a sole on a tread's top
  int touchdowns = 0, early_touchdowns = 0, late_touchdowns = 0;
  double max_touchdown_delay = 0.0;  ///< longest plan-clock hold waiting for a late contact, s
  double sim_steps = 0;           ///< mj_step calls
};

/// One sample of the physical run, for the report's plots (ZMP, forces, torques).
struct PhysicsSample {
  Timestamp t = 0.0;
  Eigen::Vector2d zmp_reference = Eigen::Vector2d::Zero();  ///< the preview's ZMP reference (world, through the controller's estimate error)
  Eigen::Vector2d zmp_measured = Eigen::Vector2d::Zero();   ///< centre of pressure of the sole contacts (world; the CoM's xy when airborne)
  Eigen::Vector3d com = Eigen::Vector3d::Zero();            ///< true centre of mass (world)
  Eigen::Vector3d com_reference = Eigen::Vector3d::Zero();  ///< the controller's CoM reference (world, as the ZMP reference)
  std::array<double, 2> foot_force{0.0, 0.0};               ///< normal force per sole, N
  LegJointVector torque = LegJointVector::Zero();           ///< applied joint torques, N m
};

class PhysicsExecutor : public RobotExecutor {
 public:
  /// `base0`, `soles0`: the initial stance (world; the legs' angles by inverse kinematics).
  /// @throws InputError when the model cannot be built (bad parameters), the legs cannot reach
  /// the stance, or physics.controller.rate_hz does not divide the physics rate.
  PhysicsExecutor(const Scene& scene, const Config& cfg, const Pose& base0, const std::array<Pose, 2>& soles0);
  ~PhysicsExecutor() override;

  MujocoWorld& world() override { return *world_; }
  void advanceTo(Timestamp t) override;
  RobotState state(Timestamp t) override;
  ImuSample imu(Timestamp t) override;
  JointSample joints(Timestamp t) override;
  ContactSample contacts(Timestamp t) override;
  Pose prepareFrame(Timestamp t) override;
  bool jitterCamera() const override { return false; }
  void startPlan(const planning::Plan& plan, const Pose& corr, const Pose& T_plan_base, Timestamp t0) override;
  Timestamp startStep(size_t k, StepRecord& rec) override;
  bool stepDone(size_t k, Timestamp now, StepRecord& rec, Timestamp& next) override;
  void stop(Timestamp now) override;
  std::string failure(Timestamp now) override;

  Timestamp now() const { return t_; }
  const PhysicsStats& stats() const { return stats_; }
  const std::vector<PhysicsSample>& samples() const { return samples_; }
  const WalkingController& controller() const { return *controller_; }
  const PhysicsRobot& robot() const { return *robot_; }

 private:
  void tick();
  void judgeContacts();
  bool fallen(std::string* why) const;

  const Config& cfg_;
  const Scene& scene_;
  LoopParams lp_;
  FootGeometry foot_;
  SolidChecker solids_;
  std::unique_ptr<MujocoWorld> world_;
  std::unique_ptr<PhysicsRobot> robot_;
  std::unique_ptr<WalkingController> controller_;
  ImuModel imu_;
  EncoderModel enc_;
  std::array<ContactDetector, 2> contact_stream_;
  double dt_ = 0.001;
  long tick_ = 0;            ///< physics steps taken
  int control_every_ = 1;    ///< physics steps per controller tick
  long n_imu_ = 0;           ///< IMU samples taken
  Timestamp t_ = 0.0;        ///< = tick_ * dt_
  ImuSample imu_sample_;
  JointSample enc_sample_;
  LegJointVector tau_ = LegJointVector::Zero();
  std::vector<int> surface_geoms_;  ///< geom -> walkable surface id (0: not a tread top)

  // The plan being executed and the judge's records of its steps.
  const planning::Plan* plan_ = nullptr;
  Pose corr_;
  Timestamp t0_ = 0.0;
  int plan_index_ = -1;
  size_t touchdowns_seen_ = 0;
  struct Landing { bool seen = false; Pose sole; Timestamp t = 0.0; };
  std::vector<Landing> landings_;     ///< per step of the current plan
  int step_edge_ticks_ = 0;           ///< edge contacts since the current step started
  std::string step_edge_;             ///< the first one
  std::optional<Eigen::Vector3d> step_edge_point_;
  double step_penetration_ = 0.0;     ///< deepest edge-contact penetration in the current step, m
  double step_apex_ = -1e9;

  PhysicsStats stats_;
  std::vector<PhysicsSample> samples_;
  Timestamp next_sample_ = 0.0;
};

}  // namespace polygmap::sim
