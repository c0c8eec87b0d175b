#pragma once
/// @file The kinematic robot: moved exactly along the plan (plus a landing-error model), its
/// IMU, encoder and contact streams synthesised from that motion, its links mocap bodies the
/// camera sees. The fast test bed; the physical robot is sim/physics/physics_executor.hpp.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "sim/humanoid_body.hpp"
#include "sim/judge.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/robot_executor.hpp"
#include "sim/sensor_models.hpp"

namespace polygmap::sim {

/// The executed (true) motion of the kinematic robot, world frame: base moves (quintic
/// smoothstep between poses, so velocity and acceleration are continuous for the IMU), swings
/// (the plan's swing profile between the true start and the true landing) and rests. Joint
/// angles by closed-form IK; rates and accelerations by central differences (h = 1 ms).
class RobotMotion {
 public:
  RobotMotion(const HumanoidDimensions& dims, const Pose& base0, const std::array<Pose, 2>& soles0);

  /// Moves the base from its pose at t0 to `to` (roll and pitch dropped) over [t0, t1].
  void addBaseMove(Timestamp t0, Timestamp t1, const Pose& to);
  /// A swing of `side` over [t0, t0 + duration of sol.profile] from req.start to req.end.
  void addSwing(Side side, Timestamp t0, const planning::SwingRequest& req, const planning::SwingSolution& sol);

  Pose base(Timestamp t) const;
  Pose sole(Side side, Timestamp t) const;
  bool swinging(Side side, Timestamp t) const;
  /// Full state; `reachable` (optional) false when IK failed for a leg (q holds the last solution).
  RobotState at(Timestamp t, bool* reachable = nullptr) const;

 private:
  struct BaseMove { Timestamp t0, t1; Pose from, to; };
  struct Swing { Timestamp t0, t1; planning::SwingRequest req; planning::SwingSolution sol; };
  bool legAngles(Timestamp t, LegJointVector& q) const;

  HumanoidKinematics kin_;
  Pose base0_;
  std::array<Pose, 2> soles0_;
  std::vector<BaseMove> base_;
  std::array<std::vector<Swing>, 2> swings_;
};

/// The kinematic robot as the closed loop's executor. A planned step's landing is the plan's
/// target (mapped to the world by the plan's correction) plus the landing-error model (loop.
/// landing_*), lowered onto the highest true surface under the sole; the swing follows the plan's
/// profile between the true ends and is judged as a swept sole box against the true solids.
class KinematicExecutor : public RobotExecutor {
 public:
  /// `base0`, `soles0`: the initial stance (world). Builds the camera's world (the scene and the
  /// robot's mocap links). @throws InputError when the legs cannot reach the stance.
  KinematicExecutor(const Scene& scene, const Config& cfg, const Pose& base0, const std::array<Pose, 2>& soles0);

  MujocoWorld& world() override { return *world_; }
  void advanceTo(Timestamp) override {}
  RobotState state(Timestamp t) override { return at(t); }
  ImuSample imu(Timestamp t) override { return imu_.sample(at(t)); }
  JointSample joints(Timestamp t) override { return enc_.sample(at(t)); }
  ContactSample contacts(Timestamp t) override { return contactSample(at(t)); }
  Pose prepareFrame(Timestamp t) override;
  bool jitterCamera() const override { return true; }
  void startPlan(const planning::Plan& plan, const Pose& corr, const Pose& T_plan_base, Timestamp t0) override;
  Timestamp startStep(size_t k, StepRecord& rec) override;
  bool stepDone(size_t k, Timestamp now, StepRecord& rec, Timestamp& next) override;
  void stop(Timestamp) override {}
  std::string failure(Timestamp) override { return {}; }

  const RobotMotion& motion() const { return motion_; }

 private:
  /// motion_.at(t), remembered for the latest t (the loop asks for one time several times).
  const RobotState& at(Timestamp t);

  const Config& cfg_;
  LoopParams lp_;
  FootGeometry foot_;
  SolidChecker solids_;
  RobotMotion motion_;
  HumanoidBody body_;
  ImuModel imu_;
  EncoderModel enc_;
  GaussianStream exec_rng_;
  Pose T_base_cam_;
  std::unique_ptr<MujocoWorld> world_;
  const planning::Plan* plan_ = nullptr;
  Pose corr_;
  Timestamp t0_ = 0.0;
  std::string step_failure_;
  RobotState cached_;
  bool cached_valid_ = false;
};

}  // namespace polygmap::sim
