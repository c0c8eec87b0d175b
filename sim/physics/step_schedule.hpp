#pragma once
/// @file The walking controller's reading of a footstep message (kuavo_msgs/
/// footPoseTargetTrajectories, `KuavoTargets`): the swings with their
/// timing and paths, the ZMP reference for the preview controller and the torso reference, all
/// in the controller's frame and on the plan's clock (s from the plan's start).
///
/// Interpretation (the KUAVO convention): entry k at time t_k puts foot footIndex at footPose
/// (index 0/1) and the torso at torsoPose; a swing starts at the previous entry's time (0 for the
/// first) and lands at its own; index 2 is double support up to t_k. The ZMP reference stays at
/// the stance foot's sole centre during a swing and moves linearly between stance centres in
/// double support; after the last entry it is at the middle of the two final sole centres. The
/// torso reference moves between the entries' torso poses along a smoothstep.

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/foot.hpp"
#include "polygmap/core/pose.hpp"
#include "io/kuavo_targets.hpp"

namespace polygmap::sim {

/// One swing of the schedule (controller frame, plan clock).
struct ScheduledSwing {
  int entry = 0;                 ///< index of its entry in the message
  Side side = Side::Left;
  double t_lift = 0.0, t_touch = 0.0;
  double t_done = 0.0;           ///< end of its weight transfer (the next swing's lift-off, or its DS entry)
  Pose target;                   ///< sole target (yaw-only rotation)
  std::vector<Eigen::Vector4d> waypoints;  ///< [x, y, z, yaw] at uniform spacing over [t_lift, t_touch]; may be empty
  double swing_height = 0.0;     ///< lift above the higher end, m
  Pose torso;                    ///< the entry's torso pose
};

/// A footstep message in the controller's frame.
class StepSchedule {
 public:
  /// A message without swings (the robot stops) moves the ZMP to the middle of the feet over this, s.
  static constexpr double kStopShift = 0.6;

  StepSchedule() = default;
  /// `T_ctrl_plan` maps the message's frame into the controller's; `feet` are the sole poses at
  /// the plan's start (controller frame), `torso0` the torso reference then, `zmp0` the ZMP
  /// reference then; `t_start` the plan clock at which the schedule takes over (<= 0 when the
  /// controller shifts the weight before the first lift-off), the ZMP reference holding still
  /// for `hold` s from then. `foot` gives the sole centre.
  /// @throws InputError for an inconsistent message (array sizes, times not increasing,
  /// non-finite values, a foot index other than 0, 1, 2).
  StepSchedule(const KuavoTargets& msg, const Pose& T_ctrl_plan, const std::array<Pose, 2>& feet,
               const Pose& torso0, const Eigen::Vector2d& zmp0, double t_start, double hold, const FootGeometry& foot);

  const std::vector<ScheduledSwing>& swings() const { return swings_; }
  /// Plan time of the last entry (after it the feet stand still), s.
  double endTime() const { return t_end_; }
  double startTime() const { return t_start_; }

  /// ZMP reference (controller frame xy) at plan time t.
  Eigen::Vector2d zmp(double t) const;
  /// Torso reference at plan time t: position and yaw, and (when not null) the position's
  /// velocity and acceleration. Between the entries' poses it follows a smoothstep (velocity
  /// continuous, zero at each entry).
  void torso(double t, Eigen::Vector3d& position, double& yaw, Eigen::Vector3d* velocity = nullptr,
             Eigen::Vector3d* acceleration = nullptr) const;
  /// The swing in progress at plan time t (t_lift <= t < t_touch), or nullptr.
  const ScheduledSwing* swingAt(double t) const;
  /// The swing foot's reference pose at plan time t of swing `s`, starting from `start` (the
  /// foot's actual pose at lift-off): the message's waypoints shifted so that they begin at
  /// `start` and end on the target (the shift fades out over the swing), or, without waypoints,
  /// the paper's profile (sine up to the higher end + swing height, cosine down; the horizontal
  /// motion a smoothstep between the ends).
  Pose swingPose(const ScheduledSwing& s, const Pose& start, double t) const;

 private:
  std::vector<ScheduledSwing> swings_;
  std::vector<std::pair<double, Eigen::Vector2d>> zmp_keys_;
  struct TorsoKey { double t; Eigen::Vector3d p; double yaw; };
  std::vector<TorsoKey> torso_keys_;
  double t_start_ = 0.0, t_end_ = 0.0;
};

/// The centre of a sole's rectangle (world / controller frame) for a sole pose.
Eigen::Vector2d soleCentreXY(const FootGeometry& foot, const Pose& sole);

}  // namespace polygmap::sim
